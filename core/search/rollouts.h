#pragma once

#include "learn/rl/product_task.h"
#include "policy/policy_file.h"

#include <functional>
#include <random>
#include <span>
#include <stop_token>

namespace ltlens::search {

// Where the actions of a rollout come from: a policy's deterministic action (the reference code
// rolls out deterministically), or a uniform random one. `compute` sees the observations of the
// whole batch once per step; `write` gives environment k's action.
class ActionSource {
public:
    virtual ~ActionSource() = default;
    virtual void compute(const policy::ObservationBatch& obs) = 0;
    virtual void write(int k, std::span<float> action, std::mt19937_64& rng) = 0;
};

// Gaussian means, or the most likely discrete action.
class PolicyActions final : public ActionSource {
public:
    PolicyActions(const policy::TorchScriptPolicy& policy, bool discrete)
        : m_policy(policy)
        , m_discrete(discrete)
    {}
    void compute(const policy::ObservationBatch& obs) override;
    void write(int k, std::span<float> action, std::mt19937_64& rng) override;

private:
    const policy::TorchScriptPolicy& m_policy;
    bool m_discrete;
    policy::GaussianBatch m_gaussian;
    Eigen::MatrixXd m_logProbs;
};

// Every discrete action equally likely, or a box action uniform on [-1, 1]^size.
class UniformActions final : public ActionSource {
public:
    explicit UniformActions(learn::ActionSpace space)
        : m_space(std::move(space))
    {}
    void compute(const policy::ObservationBatch&) override {}
    void write(int k, std::span<float> action, std::mt19937_64& rng) override;

private:
    learn::ActionSpace m_space;
};

// `visit` sees environment k's state before its policy acts there, `finished` every ended
// episode (the environment after its last step, and the episode's return).
using RolloutVisit = std::function<void(int k, const learn::ProductEnv&, std::span<const float>)>;
using RolloutFinished = std::function<void(int k, const learn::ProductEnv&, double)>;

// Runs episodes on `task`, a batch of environments side by side, until `enough` says so after an
// episode ends. Cancelled when `stop` is requested (checked once per batched step).
void rollOut(ActionSource& actions, const learn::ProductTask& task, std::mt19937_64& rng,
             const RolloutVisit& visit, const RolloutFinished& finished,
             const std::function<bool()>& enough, std::stop_token stop);

} // namespace ltlens::search
