#pragma once

#include "rl_config.h"
#include "rl_task.h"

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stop_token>
#include <string>

namespace ltlens::policy {
class TorchScriptPolicy;
}

namespace ltlens::learn {

// What a learner returns: a network (RL learners, in the policy-file format, so it can be
// saved and loaded back) or a table of log-probabilities per state (exact learners).
struct TrainedPolicy {
    std::shared_ptr<const policy::TorchScriptPolicy> network;
    Eigen::MatrixXd table; // states x actions; empty for RL learners
    TrainStats stats;
};

// Optimises a policy on a product task. Implementations are immutable and may train several
// tasks side by side on different threads; every random draw comes from `seed`.
// Throws Cancelled when `stop` is requested (checked at least once per rollout).
class Learner {
public:
    virtual ~Learner() = default;
    virtual std::string name() const = 0;
    virtual TrainedPolicy train(const RlTask& task, std::uint64_t seed, std::stop_token stop = {},
                                const ProgressCallback& progress = {}) const = 0;
};

// Exact soft value iteration on tasks with an enumerable product (RlTask::solveExactly): the
// table of the soft-optimal policy.
std::unique_ptr<Learner> makeSoftViLearner(const SoftViConfig& config);
std::unique_ptr<Learner> makePpoLearner(const PpoConfig& config, double gamma);
std::unique_ptr<Learner> makeSacLearner(const SacConfig& config, double gamma);

} // namespace ltlens::learn
