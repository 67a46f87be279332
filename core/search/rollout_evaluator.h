#pragma once

#include "learn/rl/product_task.h"
#include "recorded_episodes.h"
#include "sampled_evaluator.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <vector>

namespace ltlens::search {

struct BranchRecording;

// States drawn from rollouts of the target (its mean action, or its most likely one for
// discrete actions, as the reference code rolls out deterministically), with what every
// candidate needs at them: the observation (automaton state 0: goal and trap end an episode, so
// the states are pending ones) and the feature values. `states` are the simulator's saved
// states, for drawing.
struct SampledStates {
    std::vector<std::vector<double>> states;
    std::vector<int> times; // policy steps taken when the state was visited
    policy::ObservationBatch observations;
    Eigen::MatrixXd features; // one row per state, one column per feature
};

// The product task of `spec` (none: the automaton stays pending) with the experiment's
// environment, predicates and reward. InputError for an exact environment.
learn::ProductTask
productTaskOf(const Experiment& experiment, const std::optional<logic::Explanation>& spec,
              learn::ProductTask::Reward kind = learn::ProductTask::Reward::Automaton);

// wKL of candidates of a simulator environment (docs/method.md): each candidate is trained by
// the experiment's RL learner (N_rep replicates, the most entropic, the best-returning or the
// closest kept; seeds derived from the candidate, so never the target's), then compared with the
// target on the shared sample. Box actions: per state the closed-form Gaussian KL averaged over
// the action dimensions, weighted by 1 - H_target / H_max with H_max the entropy of a Gaussian
// of standard deviation 10 (as the reference code). Discrete actions: the categorical KL,
// weighted by 1 - H_target / log |A|.
class RolloutEvaluator final : public SampledEvaluator {
public:
    RolloutEvaluator(const Experiment& experiment,
                     std::shared_ptr<const policy::TorchScriptPolicy> target,
                     std::optional<logic::Explanation> targetSpec, std::stop_token stop = {});
    ~RolloutEvaluator() override;

    CandidateEvaluation evaluate(const logic::Explanation& e,
                                 std::stop_token stop = {}) const override;
    // The sampled states a candidate is compared on (evaluation.states); 0: it needs no training.
    int evaluationStateCount(const logic::Explanation& e) const
    {
        return static_cast<int>(evaluationStates(logic::canonicalize(e)).size());
    }
    // Whether a judgement rolls the kept policy out for its return, P(goal), P(trap) and
    // length. Racing skips them below the full budget, where nothing reads them (the return
    // filter is off while racing) and where on parking they cost more than the training.
    enum class ReturnEstimate { RollOut, Skip };
    // Scores policies trained elsewhere (racing's sessions) as evaluate scores its own
    // replicates: the kept one's wKL, return and fidelity, every replicate's wKL with several.
    // With ReturnEstimate::Skip the return figures are NaN and the filter passes, unless
    // learner.keep_replicate = best-return needs the rollouts to choose the replicate.
    CandidateEvaluation judge(const logic::Explanation& e,
                              const std::vector<learn::TrainedPolicy>& replicates,
                              std::stop_token stop = {},
                              ReturnEstimate estimate = ReturnEstimate::RollOut) const;
    StateBreakdown breakdown(const logic::Explanation& e, std::stop_token stop = {}) const override;
    const std::vector<std::string>& predicateNames() const override { return m_names; }

    int sampleSize() const override { return static_cast<int>(m_sample.states.size()); }
    std::string describeState(int s) const override;
    env::Scene sceneOfState(int s) const override;
    void predicateRobustness(int s, std::span<double> rho) const override;
    std::vector<std::string> actionNames() const override;
    bool discreteActions() const override { return m_discrete; }
    const policy::GaussianBatch& targetGaussian() const override { return m_targetGaussian; }

    const SampledStates& sample() const { return m_sample; }
    const std::shared_ptr<const policy::TorchScriptPolicy>& targetPolicy() const
    {
        return m_targetPolicy;
    }
    // Behavioural fidelity's episodes (evaluation.fidelity; empty without it): the target's and
    // a uniform random policy's, evaluation.episodes each.
    const RecordedEpisodes& targetEpisodes() const { return m_targetEpisodes; }
    const RecordedEpisodes& uniformEpisodes() const { return m_uniformEpisodes; }
    // The candidate's fidelity figures from the recorded episodes (nothing when not recorded).
    void addFidelity(CandidateEvaluation& r, const learn::ProductTask& task) const;

private:
    struct Distributions;
    struct Scored;
    struct Comparison;
    Scored prepare(const logic::Explanation& e, const learn::ProductTask& task) const;
    Scored score(const logic::Explanation& e, std::stop_token stop) const;
    void judgeInto(Scored& out, const learn::ProductTask& task,
                   const std::vector<learn::TrainedPolicy>& trainedReplicates, std::stop_token stop,
                   ReturnEstimate estimate = ReturnEstimate::RollOut) const;
    Comparison compare(const Distributions& candidate, const std::vector<int>& states) const;
    std::vector<int> evaluationStates(const logic::Explanation& e) const;
    double targetNormalisedEntropy(int s) const;
    double stateWeight(int s) const; // before normalisation
    void recordFidelityEpisodes(const learn::ProductTask& targetTask, std::stop_token stop);
    // evaluation.score = optimality-gap (rollout_gap.cpp): the branches from a seeded choice of
    // evaluation.gap_states sampled states, and a candidate's gap read off them.
    void recordGapBranches(const learn::ProductTask& continuation, std::stop_token stop);
    Scored scoreByGap(const logic::Explanation& e, const learn::ProductTask& task,
                      std::stop_token stop) const;

    Experiment m_experiment;
    std::shared_ptr<const policy::TorchScriptPolicy> m_targetPolicy;
    std::optional<logic::Explanation> m_targetSpec;
    std::vector<std::string> m_names;
    std::shared_ptr<const learn::ProductTask> m_labels; // no spec: predicate robustness
    bool m_discrete = false;
    SampledStates m_sample;
    policy::GaussianBatch m_targetGaussian;
    Eigen::MatrixXd m_targetLogProbs;    // discrete actions
    std::vector<double> m_targetEntropy; // box: mean over the dimensions, nats
    std::vector<double> m_targetRhoG;    // the target spec's rho_G per sampled state
    RecordedEpisodes m_targetEpisodes;
    RecordedEpisodes m_uniformEpisodes;
    std::shared_ptr<const BranchRecording> m_branches; // optimality-gap only
};

// Rolls the target out until 1.5 * count non-terminal states are collected, then keeps a seeded
// uniform choice of `count` of them. `task` decides when an episode ends (the target spec's
// product, or any task when the target has no spec: the environment's own ends and the time
// limit still end it).
SampledStates sampleTargetStates(const policy::TorchScriptPolicy& target,
                                 const learn::ProductTask& task, int count, std::uint64_t seed,
                                 std::stop_token stop = {});

// `episodes` episodes of the policy's mean (or most likely) action on its product task.
RolloutEpisodes rollEpisodes(const policy::TorchScriptPolicy& policy,
                             const learn::ProductTask& task, int episodes, std::uint64_t seed,
                             std::stop_token stop = {}); // Cancelled when requested

} // namespace ltlens::search
