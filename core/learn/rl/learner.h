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

// One training that can be continued (racing trains many candidates a little, then the better
// ones further). Training to N steps in one call or in several gives the same policy: nothing in
// a training depends on where it was paused. The task must outlive the session.
class TrainingSession {
public:
    virtual ~TrainingSession() = default;
    // Trains until at least `steps` environment steps in total (PPO: whole rollouts); nothing
    // when they are done already. Cancelled when `stop` is requested.
    virtual void trainTo(std::int64_t steps, std::stop_token stop = {},
                         const ProgressCallback& progress = {}) = 0;
    virtual std::int64_t stepsDone() const = 0;
    // The policy as trained so far, with the statistics so far.
    virtual TrainedPolicy policy() const = 0;
};

// Optimises a policy on a product task. Implementations are immutable and may train several
// tasks side by side on different threads; every random draw comes from `seed`.
// Throws Cancelled when `stop` is requested (checked at least once per rollout).
class Learner {
public:
    virtual ~Learner() = default;
    virtual std::string name() const = 0;
    // RL learners: start(task, seed), then trainTo(configuredSteps()).
    virtual TrainedPolicy train(const RlTask& task, std::uint64_t seed, std::stop_token stop = {},
                                const ProgressCallback& progress = {}) const;
    // A training that can be continued; InputError for learners that solve in one piece.
    virtual std::unique_ptr<TrainingSession> start(const RlTask& task, std::uint64_t seed,
                                                   std::stop_token stop = {}) const;
    // The environment steps of a full training (0: not an RL learner).
    virtual std::int64_t configuredSteps() const { return 0; }
};

// Exact soft value iteration on tasks with an enumerable product (RlTask::solveExactly): the
// table of the soft-optimal policy.
std::unique_ptr<Learner> makeSoftViLearner(const SoftViConfig& config);
std::unique_ptr<Learner> makePpoLearner(const PpoConfig& config, double gamma);
std::unique_ptr<Learner> makeSacLearner(const SacConfig& config, double gamma);

} // namespace ltlens::learn
