#pragma once

#include "logic/explanation.h"

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

namespace ltlens::search {

// The wKL given to a candidate that leaves no evaluation state (its phi_G fails on every one):
// there is nothing to compare, so it is also filtered out. The reference code uses 999 for
// failed evaluations too; a finite value keeps JSON and the tables readable.
constexpr double kNoStatesWkl = 999.0;

// The numbers of one evaluated candidate.
struct CandidateEvaluation {
    logic::Explanation canonical;
    logic::CanonicalKey key;
    std::string spec; // canonical reference format
    double wkl = 0.0;
    double utility = 0.0; // -wkl
    double expectedReturn = 0.0;
    double goalProbability = 0.0;
    double trapProbability = 0.0;
    double meanLength = 0.0;
    bool passedFilter = false; // expectedReturn > R_th
    // Behavioural fidelity: the probability that an episode satisfies the candidate's formula
    // (F reached before any G violation, within the horizon) when the target acts, and when a
    // uniform random policy acts (how much the formula rules out). The candidate's own policy
    // satisfies it with goalProbability. Exact on enumerated models, Monte Carlo on simulators;
    // NaN when not computed (evaluation.fidelity off, evaluations stored before these were).
    double targetSatisfaction = std::numeric_limits<double>::quiet_NaN();
    double uniformSatisfaction = std::numeric_limits<double>::quiet_NaN();
    // Monte Carlo estimates (simulator environments): the episodes behind each of the three
    // satisfaction figures, for their confidence intervals. 0: exact.
    int fidelityEpisodes = 0;
    // What ranks the candidate (the run's evaluation.score): the paper's wKL, or the optimality
    // gap, which leaves the wKL NaN where it trains nothing. utility = -rankedScore().
    bool rankedByGap = false;
    double gap = std::numeric_limits<double>::quiet_NaN();
    double gapTemperature = std::numeric_limits<double>::quiet_NaN(); // the improvement step's
    double rankedScore() const { return rankedByGap ? gap : wkl; }
    double entropy = 0.0; // candidate's mean normalised entropy over the evaluated states
    int evaluatedStates = 0;
    int sweeps = 0; // learner iterations (soft VI: Bellman applications)
    bool converged = true;
    double seconds = 0.0;       // total; the phases below add up to about this
    double solveSeconds = 0.0;  // labels + learner
    double returnSeconds = 0.0; // exact episode statistics
    double klSeconds = 0.0;     // weights and KL over the evaluation states
    std::string learner;
    double temperature = 0.0; // soft VI: the temperature used (calibrated or configured)
    // RL learners: the environment steps the kept replicate was trained for (racing scores
    // candidates at fractions of the budget); 0 when not known.
    std::int64_t trainedSteps = 0;
    // RL candidates with several replicates: every replicate's wKL and mean normalised entropy
    // on the evaluation states, in training order, and which one was kept. Training noise is
    // often as large as the gap between neighbouring formulas, so users see it next to the
    // kept figure. Empty with one replicate.
    std::vector<double> replicateWkl;
    std::vector<double> replicateEntropy;
    int keptReplicate = 0;
    // The learner's convergence curve when it reports one (soft VI: sup-norm Bellman residual
    // after each sweep); shown by the GUI, not exported.
    std::vector<float> residuals;
    // RL learners: the kept replicate's learning curve (environment steps, mean episode return
    // over the last 100 episodes), one point per report; shown by the GUI, not exported.
    std::vector<float> curveSteps;
    std::vector<float> curveReturns;
};

// Per-state numbers behind a wKL value, for the GUI and for exports.
struct StateBreakdown {
    std::vector<int> states; // environment state indices that were evaluated
    std::vector<double> weight;
    std::vector<double> kl;
    std::vector<double> contribution; // weight * kl
    std::vector<std::vector<double>> targetProbabilities;
    std::vector<std::vector<double>> candidateProbabilities;
    // The candidate's evaluation, when computing the breakdown scored it anyway (an RL
    // candidate's training); not kept in run stores, which hold evaluations on their own.
    std::optional<CandidateEvaluation> evaluation;
};

// What an evaluator's solver leaves behind after a candidate (exact soft VI: the converged
// values), from which the evaluation of a relative may start. Opaque to the search.
struct SolverState {
    virtual ~SolverState() = default;
};
using SolverStatePtr = std::shared_ptr<const SolverState>;

// Scores candidates. Implementations are immutable after construction and safe to call from
// several threads at once.
class Evaluator {
public:
    virtual ~Evaluator() = default;
    // `e` need not be canonical; the result carries the canonical form.
    virtual CandidateEvaluation evaluate(const logic::Explanation& e,
                                         std::stop_token stop = {}) const = 0;
    // As evaluate, with the solver started from `from` (a relative's state; null: from scratch),
    // and this candidate's own state handed back in *solved (when not null; null when the
    // evaluator keeps none). Every number lies within the solver's tolerance of evaluate's.
    virtual CandidateEvaluation evaluateFrom(const logic::Explanation& e,
                                             const SolverStatePtr& from, SolverStatePtr* solved,
                                             std::stop_token stop = {}) const
    {
        (void)from;
        if (solved)
            solved->reset();
        return evaluate(e, stop);
    }
    // Whether evaluateFrom uses its `from`: a search then orders its work so that a relative
    // is solved first.
    virtual bool warmStarts() const { return false; }
    virtual StateBreakdown breakdown(const logic::Explanation& e,
                                     std::stop_token stop = {}) const = 0;
    virtual const std::vector<std::string>& predicateNames() const = 0;
    // Equal for two candidates whose evaluations are the same numbers (exact twins: the same
    // product MDP), cheap next to an evaluation; nullopt when the evaluator shares no twins. A job
    // of several ranks evaluates one candidate of each key and copies it (twinCopy) to the rest,
    // as the evaluator does in one process.
    virtual std::optional<std::string> twinKey(const logic::Explanation& e) const
    {
        (void)e;
        return std::nullopt;
    }
};

// `twin`'s evaluation as `e`'s: the same numbers under e's canonical form, key and spec; the times
// are the copy's own (`seconds`), none of it spent on a return or a KL.
CandidateEvaluation twinCopy(const CandidateEvaluation& twin, const logic::Explanation& e,
                             const std::vector<std::string>& names, double seconds);

} // namespace ltlens::search
