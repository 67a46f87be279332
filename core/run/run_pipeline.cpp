#include "run_pipeline.h"

#include "search/local_search.h"
#include "store/run_recorder.h"
#include "util/errors.h"

namespace ltlens::run {

RunPipeline::RunPipeline(std::string command, const Experiment& experiment,
                         const search::RunSetup& setup, const logic::ExplanationSpace& space,
                         int threads, search::EvaluationCache& cache,
                         std::chrono::steady_clock::time_point started)
    : m_experiment(experiment)
    , m_space(space)
    , m_cache(cache)
    , m_result(store::newRunResult(command, experiment, setup.targetSpec,
                                   setup.targetDescription, space, threads))
    , m_started(started)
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

void RunPipeline::runCommand(const search::Evaluator& evaluator, exec::WorkerPool& pool,
                             const search::SearchEvents& events, std::stop_token stop,
                             const std::function<void(const std::string&)>& note)
{
    search::SearchRunner runner(evaluator, pool, m_cache, events);
    if (m_result.command == "search") {
        const auto starts = search::drawStarts(m_space, m_experiment.search.starts,
                                               m_experiment.search.seed,
                                               m_experiment.search.startDistribution);
        m_result.searches =
            runner.runSearches(starts, search::localSearchOptions(m_experiment), stop);
        return;
    }
    runner.exhaustive(m_space, stop);
    if (m_result.command == "landscape") {
        if (note)
            note("replaying the search from every start...");
        m_result.landscape = search::analyseLandscape(m_space, m_cache.ranked(),
                                                      search::localSearchOptions(m_experiment),
                                                      &pool);
    }
}

void RunPipeline::execute(const search::Evaluator& evaluator, exec::WorkerPool& pool,
                          search::SearchEvents events, std::stop_token stop,
                          const std::function<void(const std::string&)>& note)
{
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
    m_result.evaluations = m_cache.ranked();
    m_result.answer =
        search::answerOf(m_result.evaluations, m_experiment.evaluation.nearTieTolerance);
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
