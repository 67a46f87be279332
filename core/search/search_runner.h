#pragma once

#include "evaluation.h"
#include "exec/worker_pool.h"
#include "experiment/experiment.h"
#include "learn/rl/rl_config.h"
#include "local_search.h"
#include "logic/space.h"
#include "plausible_set.h"

#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <vector>

namespace ltlens::search {

// The order of every ranked list: candidates that passed the filter first, then by utility and
// canonical string (betterCandidate).
void rankEvaluations(std::vector<CandidateEvaluation>& evaluations);

// Evaluations by canonical key, shared by all starts of a run. Thread-safe.
class EvaluationCache {
public:
    // Consulted for a key the cache does not hold (the run store's evaluations); a hit joins
    // the cache, so ranked() lists exactly the candidates this run looked at.
    using Fallback = std::function<std::optional<CandidateEvaluation>(const logic::CanonicalKey&)>;
    void setFallback(Fallback fallback);

    std::optional<CandidateEvaluation> find(const logic::CanonicalKey& key) const;
    void insert(const CandidateEvaluation& e);
    int size() const;
    // Every evaluation, best first.
    std::vector<CandidateEvaluation> ranked() const;

private:
    mutable std::mutex m_mutex;
    mutable std::unordered_map<logic::CanonicalKey, CandidateEvaluation, logic::CanonicalKeyHash>
        m_map;
    Fallback m_fallback;
};

// What an evaluation source gives back: the evaluation, and whether this process computed it.
struct SourcedEvaluation {
    CandidateEvaluation evaluation;
    bool computed = true;
    SolverStatePtr state; // what the solver left, when computed here (warm starts)
};
using ComputeEvaluation = std::function<CandidateEvaluation(std::stop_token)>;
// Obtains a candidate the cache does not hold, on a worker thread: the run store uses it to let
// several processes share one space (a candidate another process has stored is read, one it is
// computing is waited for). `compute` evaluates it here. With `mayDefer`, nullopt puts the
// candidate back until the rest of the batch is done; without, a result is required.
using EvaluationSource = std::function<std::optional<SourcedEvaluation>(
    const logic::CanonicalKey&, bool mayDefer, std::stop_token, const ComputeEvaluation& compute)>;

// Callbacks for observers (CLI progress, GUI). evaluationStarted/Finished run on worker threads
// and must be thread-safe; the others run on the thread that drives the search. `source`, when
// set, is asked for every candidate the cache does not hold.
struct SearchEvents {
    std::function<void(int start, const logic::Explanation&)> evaluationStarted;
    std::function<void(int start, const CandidateEvaluation&, bool cached)> evaluationFinished;
    // RL candidates: each learning-curve point of a training while it runs, from the worker's
    // thread (PPO: after every update).
    std::function<void(int start, const logic::Explanation&, const learn::TrainProgress&)>
        trainingProgress;
    std::function<void(const SearchTrace&, const StepRecord&)> stepFinished;
    std::function<void(const SearchTrace&)> searchFinished;
    EvaluationSource source;
};

// Runs searches and exhaustive evaluations on a worker pool. A batch's candidates run side by
// side; results are collected in batch order, so nothing depends on the thread count.
class SearchRunner {
public:
    SearchRunner(const Evaluator& evaluator, exec::WorkerPool& pool, EvaluationCache& cache,
                 SearchEvents events = {});

    // `node` (optional): the candidate whose neighbourhood this is. With an evaluator that
    // warm-starts, the batch's solves start from the node's solution when the runner still holds
    // it (a node in the batch and not yet evaluated is evaluated first, on its own).
    std::vector<CandidateEvaluation> evaluateBatch(const std::vector<logic::Explanation>& batch,
                                                   int start, std::stop_token stop,
                                                   const logic::Explanation* node = nullptr);
    SearchTrace runStart(int index, const logic::Explanation& startNode,
                         const LocalSearchOptions& options, std::stop_token stop);
    // With starts side by side, runSearches runs every start at once, each on a thread of its
    // own that hands its batches to the pool: enough work in flight for many workers (a job of
    // several MPI ranks). The traces are the same either way, since a candidate's evaluation
    // depends on nothing but the candidate; a candidate that two starts want at once is
    // evaluated once. Events then come from several threads.
    void setStartsSideBySide(bool on) { m_startsSideBySide = on; }
    std::vector<SearchTrace> runSearches(const std::vector<logic::Explanation>& starts,
                                         const LocalSearchOptions& options, std::stop_token stop);
    // Every class of the space, in chains of neighbours (exhaustiveChains), each chain one job
    // whose candidates start from the previous one's solution.
    std::vector<CandidateEvaluation> exhaustive(const logic::ExplanationSpace& space,
                                                std::stop_token stop);

    // The most solver states the runner keeps for warm starts (the latest ones).
    static constexpr size_t kKeptStates = 192;

private:
    exec::JobHandle<std::optional<SourcedEvaluation>> submit(const logic::Explanation& e, int start,
                                                             bool mayDefer, std::stop_token stop,
                                                             SolverStatePtr from = {});
    // One candidate on a worker: through the source when there is one, else computed here.
    std::optional<SourcedEvaluation> evaluateOne(const logic::Explanation& e, int start,
                                                 bool mayDefer, std::stop_token stop,
                                                 const SolverStatePtr& from);
    SolverStatePtr keptState(const logic::CanonicalKey& key) const;
    // Called in a fixed order (batch order), so that which states are kept never depends on
    // the scheduling.
    void keepState(const logic::CanonicalKey& key, SolverStatePtr state);

    using Job = exec::JobHandle<std::optional<SourcedEvaluation>>;
    // A job evaluating `key` for any batch, or a new one submitted; nullopt when the cache holds
    // it (`cached` then has it). `owner`: whether this batch submitted the job.
    std::optional<Job> jobFor(const logic::Explanation& e, const logic::CanonicalKey& key,
                              int start, std::stop_token stop, const SolverStatePtr& from,
                              std::optional<CandidateEvaluation>& cached, bool& owner);
    void landed(const logic::CanonicalKey& key); // the cache has it: no job is in flight

    const Evaluator& m_evaluator;
    exec::WorkerPool& m_pool;
    EvaluationCache& m_cache;
    SearchEvents m_events;
    bool m_startsSideBySide = false;
    std::mutex m_flightMutex;
    std::unordered_map<logic::CanonicalKey, Job, logic::CanonicalKeyHash> m_inFlight;
    mutable std::mutex m_statesMutex;
    std::unordered_map<logic::CanonicalKey, SolverStatePtr, logic::CanonicalKeyHash> m_states;
    std::deque<logic::CanonicalKey> m_stateOrder; // oldest first
};

// The walk of the exhaustive run: every class once, each step to an unvisited neighbour of the
// last class when there is one (in neighbourhood order), else to the first unvisited class;
// cut into chains of `length`. Fixed by the space alone.
std::vector<std::vector<logic::Explanation>> exhaustiveChains(const logic::ExplanationSpace& space,
                                                              size_t length);

LocalSearchOptions localSearchOptions(const Experiment& experiment);

// Seeded random starts: uniform over the space's valid bit vectors, or over its classes.
std::vector<logic::Explanation> drawStarts(const logic::ExplanationSpace& space, int count,
                                           std::uint64_t seed, StartDistribution distribution);

// Candidates whose scores differ by at most kTwinTolerance + kTwinRelativeTolerance * the larger
// score are exact twins: the same answer to the method. The relative part covers solver
// tolerance: a warm-started solve lands within 1e-9 of a cold one, so twins solved from
// different starting values differ there.
inline constexpr double kTwinTolerance = 1e-12;
inline constexpr double kTwinRelativeTolerance = 1e-8;
double twinLimit(double score); // the largest score that is still a twin of `score`
// Predicates a candidate's canonical formula uses.
int literalCount(const CandidateEvaluation& e);
bool isTwin(const CandidateEvaluation& a, const CandidateEvaluation& b);

// The answer of a run among the candidates that passed the filter: of the exact twins with the
// lowest wKL (`twins`, the answer first), the one with the fewest literals, ties broken by the
// canonical string; and every candidate within the relative tolerance of its wKL (the near-tie
// set, best first); and the plausible set.
struct Answer {
    std::optional<CandidateEvaluation> best;
    std::vector<CandidateEvaluation> twins;
    std::vector<CandidateEvaluation> nearTies;
    PlausibleSet plausible; // plausibleSetOf(evaluations, nearTies)
};
// What the answer is chosen by: the wKL each evaluation carries (with several replicates, the
// kept one's: the paper's rule), or the mean of its replicates' wKLs (a race, whose finalists
// all have replicates: the answer is then the plausible set's reference).
enum class AnswerScore { Kept, ReplicateMean };
Answer answerOf(const std::vector<CandidateEvaluation>& evaluations, double relativeTolerance,
                AnswerScore score = AnswerScore::Kept);

// Single-start reliability: with every class evaluated, replay Algorithm 1 from every start.
struct LandscapeOptimum {
    logic::CanonicalKey key;
    std::string spec;
    double wkl = 0.0;
    int vectorStarts = 0; // bit-vector starts whose best-so-far ends here
    int classStarts = 0;  // class-representative starts whose best-so-far ends here
};
struct Landscape {
    int vectorStarts = 0;
    int classStarts = 0;
    std::optional<CandidateEvaluation> best;
    double successVectors = 0.0; // probability that one uniformly drawn bit-vector start finds best
    double successClasses = 0.0;
    double meanEvaluated = 0.0;           // distinct candidates per start
    std::vector<LandscapeOptimum> optima; // most frequent first
};
Landscape analyseLandscape(const logic::ExplanationSpace& space,
                           const std::vector<CandidateEvaluation>& all,
                           const LocalSearchOptions& options, exec::WorkerPool* pool = nullptr);

} // namespace ltlens::search
