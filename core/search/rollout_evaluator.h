#pragma once

#include "sampled_evaluator.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <vector>

namespace ltlens::search {

// States drawn from rollouts of the target (its mean action, as the reference code rolls out
// deterministically), with the observations every policy sees at them (automaton state 0: goal
// and trap end an episode, so the states are pending ones).
template <class State>
struct SampledStates {
    std::vector<State> states;
    policy::ObservationBatch observations;
};

// wKL of candidates of a continuous environment (docs/method.md, continuous actions),
// for any `World` that describes one (ParkingWorld, NavigationWorld: its state, product task
// and environment types, observation encoding, episode ends, captions and scene). Each
// candidate is trained by the experiment's RL learner (N_rep replicates, the most entropic or
// the best-returning kept; seeds derived from the candidate, so never the target's), then
// compared with the target on the shared sample: per state the closed-form Gaussian KL averaged
// over the action dimensions, weighted by 1 - H_target / H_max with H_max the entropy of a
// Gaussian of standard deviation 10 (as the reference code). A state-independent log-std makes
// these weights equal at every state.
template <class World>
class RolloutEvaluator final : public SampledEvaluator {
public:
    using State = typename World::State;
    using Task = typename World::Task;

    RolloutEvaluator(const Experiment& experiment,
                     std::shared_ptr<const policy::TorchScriptPolicy> target,
                     std::optional<logic::Explanation> targetSpec, std::stop_token stop = {});
    ~RolloutEvaluator() override;

    CandidateEvaluation evaluate(const logic::Explanation& e,
                                 std::stop_token stop = {}) const override;
    StateBreakdown breakdown(const logic::Explanation& e, std::stop_token stop = {}) const override;
    const std::vector<std::string>& predicateNames() const override { return m_names; }

    int sampleSize() const override { return static_cast<int>(m_sample.states.size()); }
    std::string describeState(int s) const override;
    env::Scene sceneOfState(int s) const override;
    void predicateRobustness(int s, std::span<double> rho) const override;
    std::vector<std::string> actionNames() const override { return World::actionNames(); }
    const policy::GaussianBatch& targetGaussian() const override { return m_target; }

    const SampledStates<State>& sample() const { return m_sample; }

private:
    struct Scored;
    struct Comparison;
    Scored score(const logic::Explanation& e, std::stop_token stop) const;
    Comparison compare(const policy::GaussianBatch& candidate,
                       const std::vector<int>& states) const;
    std::vector<int> evaluationStates(const logic::Explanation& e) const;

    Experiment m_experiment;
    std::shared_ptr<const policy::TorchScriptPolicy> m_targetPolicy;
    std::optional<logic::Explanation> m_targetSpec;
    std::vector<std::string> m_names;
    std::shared_ptr<const Task> m_labels; // no spec: predicate robustness for the GUI
    SampledStates<State> m_sample;
    policy::GaussianBatch m_target;
    std::vector<double> m_targetEntropy; // mean over the dimensions, nats
    std::vector<double> m_targetRhoG;    // the target spec's rho_G per sampled state
};

// Rolls the target out until 1.5 * count non-terminal states are collected, then keeps a seeded
// uniform choice of `count` of them. `task` decides when an episode ends (the target spec's
// product, or any task when the target has no spec: the environment's own ends and the time
// limit still end it).
template <class World>
SampledStates<typename World::State>
sampleTargetStates(const policy::TorchScriptPolicy& target, const typename World::Task& task,
                   int count, std::uint64_t seed, std::stop_token stop = {});

// `episodes` episodes of the policy's mean action on its product task.
template <class World>
RolloutEpisodes rollEpisodes(const policy::TorchScriptPolicy& policy,
                             const typename World::Task& task, int episodes, std::uint64_t seed,
                             std::stop_token stop = {}); // Cancelled when requested

} // namespace ltlens::search
