#pragma once

#include "env/parking/parking.h"
#include "evaluation.h"
#include "experiment/experiment.h"
#include "learn/rl/learner.h"
#include "policy/policy_file.h"

#include <memory>
#include <optional>
#include <stop_token>
#include <vector>

namespace ltlens::learn {
class ParkingTask;
}

namespace ltlens::search {

// States for the parking evaluator: drawn from rollouts of the target policy (its mean action,
// as the reference code rolls out deterministically), with the observations every policy sees
// at them (automaton state 0: goal and trap end an episode, so the states are pending ones).
struct ParkingSample {
    std::vector<env::parking::State> states;
    policy::ObservationBatch observations;
};

// Rolls the target out until 1.5 * count non-terminal states are collected, then keeps a seeded
// uniform choice of `count` of them. `task` decides when an episode ends (the target spec's
// product, or any task when the target has no spec: crashes and the time limit still end it).
ParkingSample sampleTargetStates(const policy::TorchScriptPolicy& target,
                                 const learn::ParkingTask& task, int count, std::uint64_t seed);

// How an episode ended: the goal (a crash in the step that reaches it still satisfies the
// formula), the trap or a crash, or the time limit.
enum class EpisodeEnd { Goal, Trap, TimeLimit };
EpisodeEnd episodeEnd(int automatonState, bool crashed);

// Monte-Carlo statistics of a policy on its product task, with its mean action.
struct ParkingEpisodes {
    double meanReturn = 0.0;
    double goalProbability = 0.0;
    double trapProbability = 0.0; // the automaton's trap, or a crash that missed the goal
    double crashProbability = 0.0;
    double meanLength = 0.0;
};
ParkingEpisodes rollParkingEpisodes(const policy::TorchScriptPolicy& policy,
                                    const learn::ParkingTask& task, int episodes,
                                    std::uint64_t seed);

// Trains a parking policy for `spec` with the experiment's RL learner (ppo or sac).
learn::TrainedPolicy trainParkingPolicy(const Experiment& experiment,
                                        const logic::Explanation& spec,
                                        const LearnerConfig& learner, std::uint64_t seed,
                                        std::stop_token stop = {},
                                        const learn::ProgressCallback& progress = {});

// wKL of parking candidates (design.md, "Utility", continuous actions): each candidate is trained
// by the experiment's RL learner (N_rep replicates, the most entropic kept; seeds derived from
// the candidate, so never the target's), then compared with the target on the shared sample:
// per state the closed-form Gaussian KL averaged over the two action dimensions, weighted by
// 1 - H_target / H_max with H_max the entropy of a Gaussian of standard deviation 10 (as the
// reference code). A state-independent log-std makes these weights equal at every state.
class ParkingEvaluator : public Evaluator {
public:
    ParkingEvaluator(const Experiment& experiment,
                     std::shared_ptr<const policy::TorchScriptPolicy> target,
                     std::optional<logic::Explanation> targetSpec);
    ~ParkingEvaluator() override;

    CandidateEvaluation evaluate(const logic::Explanation& e,
                                 std::stop_token stop = {}) const override;
    StateBreakdown breakdown(const logic::Explanation& e, std::stop_token stop = {}) const override;
    const std::vector<std::string>& predicateNames() const override { return m_names; }

    const ParkingSample& sample() const { return m_sample; }
    const policy::GaussianBatch& targetGaussian() const { return m_target; }

private:
    struct Scored;
    Scored score(const logic::Explanation& e, std::stop_token stop) const;
    std::vector<int> evaluationStates(const logic::Explanation& e) const;

    Experiment m_experiment;
    std::shared_ptr<const policy::TorchScriptPolicy> m_targetPolicy;
    std::optional<logic::Explanation> m_targetSpec;
    std::vector<std::string> m_names;
    ParkingSample m_sample;
    policy::GaussianBatch m_target;
    std::vector<double> m_targetEntropy; // mean over the dimensions, nats
    std::vector<double> m_targetRhoG;    // the target spec's rho_G per sampled state
};

// Differential entropy of a Gaussian with this log-std: (1 + ln(2 pi sigma^2)) / 2.
double gaussianEntropy(double logStd);

} // namespace ltlens::search
