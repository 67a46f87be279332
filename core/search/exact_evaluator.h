#pragma once

#include "evaluation.h"
#include "experiment/experiment.h"
#include "learn/exact_product.h"
#include "learn/rl/rl_config.h"

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stop_token>
#include <unordered_map>

namespace ltlens::search {

// A policy's log-probabilities floored at kLogFloor, and their probabilities: computed once per
// candidate (vectorised) and shared by its KL, entropy and episode statistics.
struct PolicyRows {
    Eigen::ArrayXXd floored;     // max(log pi, kLogFloor), states x actions
    Eigen::MatrixXd probability; // exp(floored)
};
PolicyRows policyRows(const Eigen::MatrixXd& logPolicy, learn::Kernels kernels);

// A policy an RL learner trained on an exact product, judged on every state.
struct ExactTrained {
    Eigen::MatrixXd logPolicy; // states x actions
    learn::TrainStats stats;
};
// Trains a candidate with an RL learner on the environment's exact model (its RL task).
using ExactRlTrainer = std::function<ExactTrained(
    const logic::Explanation& spec, const LearnerConfig& learner,
    const automaton::RewardConfig& reward, std::uint64_t seed, std::stop_token stop)>;

// The experiment's learner (soft value iteration by default, optionally with its temperature
// calibrated to the target's entropy; or RL replicates, keeping the most entropic) on a
// candidate's exact product, then wKL against the target's action distributions on the
// configured evaluation states (docs/method.md). Any enumerated environment: capture-the-flag's
// factored product or a finite model's.
class ExactEvaluator : public Evaluator {
public:
    // targetLogPolicy: log pi_target(a|s) for every environment state (states x actions).
    // targetSpec: the target's explanation when known (needed for states = both-non-trap).
    // trainRl: RL candidates (learner.type ppo); without it only soft-vi is accepted.
    ExactEvaluator(const Experiment& experiment, std::shared_ptr<const learn::ExactProduct> product,
                   Eigen::MatrixXd targetLogPolicy, std::optional<logic::Explanation> targetSpec,
                   ExactRlTrainer trainRl = {});

    CandidateEvaluation evaluate(const logic::Explanation& e,
                                 std::stop_token stop = {}) const override;
    bool warmStarts() const override { return m_learnerConfig.warmStart; }
    // Soft VI starts from the relative's converged values (learner.warm_start).
    CandidateEvaluation evaluateFrom(const logic::Explanation& e, const SolverStatePtr& from,
                                     SolverStatePtr* solved,
                                     std::stop_token stop = {}) const override;
    StateBreakdown breakdown(const logic::Explanation& e, std::stop_token stop = {}) const override;
    const std::vector<std::string>& predicateNames() const override { return m_names; }
    // A 128-bit hash of the candidate's product MDP (its arrivals, rewards and evaluation
    // states), when soft VI shares twins.
    std::optional<std::string> twinKey(const logic::Explanation& e) const override;

    const learn::ExactProduct& product() const { return *m_product; }
    const Eigen::MatrixXd& targetLogPolicy() const { return m_targetLogPolicy; }
    // Normalised entropy H/H_max of the target per state.
    const Eigen::VectorXd& targetEntropy() const { return m_targetEntropy; }
    // Expected visits of each state under the target, summing to 1 (states = target-visits).
    const Eigen::VectorXd& targetVisits() const { return m_targetVisits; }

private:
    struct Solved;
    // states: the candidate's evaluation states (RL replicates and calibration are judged on them).
    // warm (may be null): the values the first solve starts from.
    Solved solveCandidate(const logic::Explanation& e, const std::vector<int>& states,
                          learn::ArrivalLabels labels, const Eigen::VectorXd* warm,
                          std::stop_token stop) const;
    // evaluation.score = optimality-gap: the target's gap under e, its improved policy as the
    // candidate's.
    Solved gapOfTarget(const logic::Explanation& e, const std::vector<int>& states,
                       learn::ArrivalLabels labels, const Eigen::VectorXd* warm,
                       std::stop_token stop) const;
    std::vector<double> normalisedWeights(const std::vector<int>& states) const;
    std::vector<int> evaluationStates(const logic::Explanation& e) const;
    // The evaluation of the canonical candidate `c` from its solved policy.
    CandidateEvaluation scored(const logic::Explanation& c, const std::vector<int>& states,
                               const Solved& solved,
                               std::chrono::steady_clock::time_point start) const;
    double baseWeight(int s) const; // before normalisation
    // wKL of a candidate policy on (non-empty) evaluation states.
    double weightedKl(const Eigen::MatrixXd& logPolicy, const std::vector<int>& states) const;
    double weightedKl(const PolicyRows& rows, const std::vector<int>& states) const;
    double targetMeanEntropy(const std::vector<int>& states) const;
    double candidateMeanEntropy(const Eigen::MatrixXd& logPolicy,
                                const std::vector<int>& states) const;
    double candidateMeanEntropy(const PolicyRows& rows, const std::vector<int>& states) const;

    EvaluationConfig m_evaluation;
    LearnerConfig m_learnerConfig;
    learn::SoftViConfig m_learner;
    automaton::RewardConfig m_reward;
    std::shared_ptr<const learn::ExactProduct> m_product;
    ExactRlTrainer m_trainRl;
    Eigen::MatrixXd m_targetLogPolicy;
    // The target's and the uniform policy's rows, computed once (PolicyRows).
    Eigen::ArrayXXd m_targetFloored;
    Eigen::MatrixXd m_targetProbability, m_uniformProbability;
    Eigen::VectorXd m_targetEntropy;
    Eigen::VectorXd m_targetVisits; // normalised expected visits (states = target-visits only)
    std::optional<logic::Explanation> m_targetSpec;
    std::vector<std::string> m_names;
    // Soft VI is a function of the product MDP: candidates with the same arrival labels, rewards
    // and evaluation states (twins) get the same numbers, so the later ones copy the first's.
    // Keyed by a 128-bit digest of the three.
    struct Digest {
        std::uint64_t a = 0, b = 0;
        friend bool operator==(const Digest&, const Digest&) = default;
    };
    struct DigestHash {
        size_t operator()(const Digest& d) const { return static_cast<size_t>(d.a); }
    };
    static Digest digestOf(const learn::ArrivalLabels& labels, const std::vector<int>& states);
    bool sharesTwins() const;
    static constexpr size_t kMaxTwinMemo = 65536;
    mutable std::mutex m_twinMutex;
    mutable std::unordered_map<Digest, CandidateEvaluation, DigestHash> m_twins;
};

// True when at least 99% of the rows of a log-policy (states x actions) are uniform (every
// log-probability within 1e-4 of -log(actions)).
bool isUniformPolicy(const Eigen::MatrixXd& logPolicy);

// Trains the exact soft-optimal policy for `spec` (a target from a spec, or a candidate).
Eigen::MatrixXd trainTabularPolicy(const learn::ExactProduct& product,
                                   const logic::Explanation& spec, const LearnerConfig& learner,
                                   const automaton::RewardConfig& reward,
                                   learn::FixedPointStats* stats = nullptr,
                                   std::stop_token stop = {}); // Cancelled when requested

} // namespace ltlens::search
