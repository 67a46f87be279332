#include "run_pipeline.h"

#include "search/local_search.h"
#include "search/racing.h"
#include "search/start_statistics.h"
#include "store/run_recorder.h"
#include "util/errors.h"

#include <algorithm>
#include <cstdio>

namespace ltlens::run {

RunPipeline::RunPipeline(std::string command, const Experiment& experiment,
                         const search::RunSetup& setup, const logic::ExplanationSpace& space,
                         int threads, search::EvaluationCache& cache,
                         std::chrono::steady_clock::time_point started)
    : m_experiment(experiment)
    , m_space(space)
    , m_cache(cache)
    , m_result(store::newRunResult(command, experiment, setup.targetSpec, setup.targetDescription,
                                   space, threads))
    , m_started(started)
    , m_sampled(setup.sampled)
{
    if (command != "search" && command != "exhaustive" && command != "landscape")
        throw std::invalid_argument("RunPipeline: unknown command '" + command + "'");
}

RunPipeline::~RunPipeline() = default;

void RunPipeline::recordIn(std::shared_ptr<store::RunStore> store,
                           const store::EvaluationContext& context)
{
    m_recorder = std::make_unique<store::RunRecorder>(
        std::move(store), m_result, context,
        store::runHash(m_result.command, m_experiment, context));
    m_recorder->attach(m_cache);
}

double RunPipeline::secondsSoFar() const
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_started).count();
}

namespace {

// At most this many starts times search.starts: a lattice whose best no two starts agree on
// stops somewhere.
constexpr int kMaxStartsFactor = 100;

std::string seconds(double s)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.3g s", s);
    return text;
}

std::string startsText(int n)
{
    return std::to_string(n) + (n == 1 ? " start" : " starts");
}

} // namespace

double
RunPipeline::exhaustiveSecondsLeft(const std::vector<search::CandidateEvaluation>& evaluated) const
{
    double computed = 0.0;
    for (const auto& e : evaluated)
        computed += e.seconds;
    const auto count = static_cast<int>(evaluated.size());
    if (count == 0)
        return -1.0;
    const int left = m_space.classCount() - count;
    return left * (computed / count) / std::max(1, m_result.threads);
}

// search.strategy = auto: every class when the estimate from the candidates measured so far fits
// the budget, else starts until the best has been reached by search.confirmations of them.
void RunPipeline::runAutoSearch(search::SearchRunner& runner, std::stop_token stop,
                                const std::function<void(const std::string&)>& note)
{
    const auto& c = m_experiment.search;
    const auto options = search::localSearchOptions(m_experiment);
    const int maxStarts = c.starts * kMaxStartsFactor;
    const auto starts = search::drawStarts(m_space, maxStarts, c.seed, c.startDistribution);
    for (int k = 0; k < maxStarts; ++k) {
        // One ranked copy per start serves the estimate, the answer and the start statistics.
        const auto evaluated = m_cache.ranked();
        const double left = exhaustiveSecondsLeft(evaluated);
        if (left >= 0.0 && secondsSoFar() + left <= c.budgetSeconds) {
            if (note)
                note("evaluating every class: about " + seconds(left) + " left, within the " +
                     seconds(c.budgetSeconds) + " budget");
            runner.exhaustive(m_space, stop);
            m_result.strategy =
                "auto: every class (" +
                (k == 0 ? std::string("before any start") : "after " + startsText(k)) +
                ", the rest estimated at " + seconds(left) + " of the " + seconds(c.budgetSeconds) +
                " budget)";
            return;
        }
        if (k >= c.starts) {
            const auto answer = search::answerOf(evaluated, 0.0);
            const auto stats = search::startStatistics(m_result.searches, answer, evaluated);
            if (stats.atAnswer >= c.confirmations) {
                m_result.strategy = "auto: " + startsText(k) + ", the best reached by " +
                                    std::to_string(stats.atAnswer) + " (every class estimated at " +
                                    seconds(secondsSoFar() + left) + ")";
                return;
            }
            if (secondsSoFar() >= c.budgetSeconds) {
                m_result.strategy = "auto: " + startsText(k) + ", stopped by the " +
                                    seconds(c.budgetSeconds) + " budget with the best reached by " +
                                    std::to_string(stats.atAnswer);
                return;
            }
        }
        m_result.searches.push_back(
            runner.runStart(k, starts[static_cast<size_t>(k)], options, stop));
    }
    m_result.strategy = "auto: " + std::to_string(maxStarts) + " starts (the most it makes)";
}

// search.strategy = racing. Its trainings at fractions of the budget and its extra replicates
// are not the experiment's evaluations of a candidate, so they stay out of the cache; the store
// keeps them as the race's phases, so that a stopped race continues, and the run lists its
// finalists.
void RunPipeline::runRacing(const search::Evaluator& evaluator, exec::WorkerPool& pool,
                            std::stop_token stop)
{
    const search::SearchEvents& events = m_unstoredEvents;
    const auto* sampled = dynamic_cast<const search::RolloutEvaluator*>(&evaluator);
    if (!sampled)
        sampled = dynamic_cast<const search::RolloutEvaluator*>(m_sampled.get());
    if (!sampled)
        throw InputError("search.strategy = racing needs RL candidates on a simulator; " +
                         m_experiment.environment.name() +
                         " is evaluated on its exact model (use auto)");
    std::vector<logic::Explanation> candidates;
    for (const auto& c : m_space.classes())
        candidates.push_back(c.canonical);
    const search::RacePhases phases = m_recorder ? m_recorder->racePhases() : search::RacePhases{};
    auto outcome = search::race(
        *sampled, m_experiment, candidates, pool, stop,
        [&](const search::CandidateEvaluation& e) {
            if (events.evaluationFinished)
                events.evaluationFinished(-1, e, false);
        },
        phases,
        [&](const logic::Explanation& candidate, const learn::TrainProgress& p) {
            if (events.trainingProgress)
                events.trainingProgress(-1, candidate, p);
        });
    std::sort(outcome.finalists.begin(), outcome.finalists.end(), search::betterCandidate);
    if (m_recorder && !outcome.rounds.empty())
        m_recorder->linkFinalists(outcome.finalists, outcome.rounds.back().steps);
    m_result.racePhasesComputed = outcome.phasesComputed;
    m_result.racePhasesRecalled = outcome.phasesRecalled;
    m_result.evaluations = std::move(outcome.finalists);
    m_result.raceRounds = std::move(outcome.rounds);
    m_result.raceEliminated = std::move(outcome.eliminated);
    m_result.strategy = outcome.summary;
    m_raced = true;
}

void RunPipeline::runCommand(const search::Evaluator& evaluator, exec::WorkerPool& pool,
                             const search::SearchEvents& events, std::stop_token stop,
                             const std::function<void(const std::string&)>& note)
{
    search::SearchRunner runner(evaluator, pool, m_cache, events);
    runner.setStartsSideBySide(m_startsSideBySide);
    if (m_result.command == "search") {
        const auto& c = m_experiment.search;
        if (c.strategy == SearchStrategy::Auto)
            return runAutoSearch(runner, stop, note);
        if (c.strategy == SearchStrategy::Racing)
            return runRacing(evaluator, pool, stop);
        m_result.strategy = toString(c.strategy);
        if (c.strategy == SearchStrategy::Exhaustive) {
            runner.exhaustive(m_space, stop);
            return;
        }
        const auto starts = search::drawStarts(m_space, c.starts, c.seed, c.startDistribution);
        m_result.searches =
            runner.runSearches(starts, search::localSearchOptions(m_experiment), stop);
        return;
    }
    m_result.strategy = m_result.command;
    runner.exhaustive(m_space, stop);
    if (m_result.command == "landscape") {
        if (note)
            note("replaying the search from every start...");
        m_result.landscape = search::analyseLandscape(
            m_space, m_cache.ranked(), search::localSearchOptions(m_experiment), &pool);
    }
}

void RunPipeline::execute(const search::Evaluator& evaluator, exec::WorkerPool& pool,
                          search::SearchEvents events, std::stop_token stop,
                          const std::function<void(const std::string&)>& note)
{
    // Racing reports its phases through the events as they come, never as evaluations to store.
    m_unstoredEvents = events;
    if (m_recorder)
        events = m_recorder->wrap(std::move(events), m_cache);
    try {
        runCommand(evaluator, pool, events, stop, note);
    } catch (const Cancelled&) {
        if (m_recorder)
            m_recorder->finish(m_cache, store::RunStatus::Stopped, secondsSoFar());
        throw;
    } catch (...) {
        failed();
        throw;
    }
    // The best over all starts' best-so-far candidates is the best of everything evaluated.
    if (!m_raced)
        m_result.evaluations = m_cache.ranked();
    m_result.answer =
        search::answerOf(m_result.evaluations, m_experiment.evaluation.nearTieTolerance,
                         m_raced ? search::AnswerScore::ReplicateMean : search::AnswerScore::Kept);
    m_result.wallSeconds = secondsSoFar();
}

void RunPipeline::finish()
{
    if (m_recorder)
        m_recorder->finish(m_cache, store::RunStatus::Finished, m_result.wallSeconds,
                           m_result.landscape);
}

void RunPipeline::failed() noexcept
{
    if (!m_recorder)
        return;
    try {
        m_recorder->finish(m_cache, store::RunStatus::Failed, secondsSoFar());
    } catch (...) {
        // The first error is the one to report.
    }
}

} // namespace ltlens::run
