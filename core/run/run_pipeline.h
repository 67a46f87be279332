#pragma once

#include "exec/worker_pool.h"
#include "experiment/experiment.h"
#include "logic/space.h"
#include "search/run_setup.h"
#include "search/search_runner.h"
#include "store/run_result.h"
#include "store/run_store.h"

#include <chrono>
#include <functional>
#include <memory>
#include <stop_token>
#include <string>

namespace ltlens::store {
class RunRecorder;
}

namespace ltlens::run {

// One run of the method, wired the same way for every front end: the run's record (its command,
// experiment, target and space), the store that serves and keeps its evaluations, the runner,
// the answer and the status the run ends with. The CLI's search, exhaustive and landscape
// commands and the explorer's runs are all this.
class RunPipeline {
public:
    // command: "search" (starts and seed from the experiment), "exhaustive" or "landscape"
    // (exhaustive, then the greedy search replayed from every start).
    // `started`: where the run's wall time counts from (the CLI counts its setup in).
    RunPipeline(std::string command, const Experiment& experiment, const search::RunSetup& setup,
                const logic::ExplanationSpace& space, int threads, search::EvaluationCache& cache,
                std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now());
    ~RunPipeline();
    RunPipeline(const RunPipeline&) = delete;
    RunPipeline& operator=(const RunPipeline&) = delete;

    // Keeps the run in `store` under `context`: an unfinished run with the same inputs is taken
    // up, stored evaluations are re-used and new ones committed as they finish. Before execute.
    void recordIn(std::shared_ptr<store::RunStore> store, const store::EvaluationContext& context);
    const store::RunRecorder* recorder() const { return m_recorder.get(); }
    // The paper's multi-start search with every start at once (SearchRunner::setStartsSideBySide):
    // for an evaluator with many workers behind it. Before execute.
    void runStartsSideBySide(bool on) { m_startsSideBySide = on; }

    // Runs the command with `evaluator` (the setup's, or a wrapper of it) on `pool`; `events`
    // gain storing. Afterwards result() holds the evaluations, the answer, the searches or the
    // landscape and the wall time. On Cancelled or an error the run is recorded as stopped or
    // failed and the exception goes on. `note` hears what the run does between evaluations.
    void execute(const search::Evaluator& evaluator, exec::WorkerPool& pool,
                 search::SearchEvents events, std::stop_token stop,
                 const std::function<void(const std::string&)>& note = {});
    const store::RunResult& result() const { return m_result; }

    // Records the run as finished: once its files are written, for a front end that writes
    // them, so that a run whose files could not be written stays resumable.
    void finish();
    // Records the run as failed when the store still can, hiding no earlier error.
    void failed() noexcept;
    double secondsSoFar() const;

private:
    void runAutoSearch(search::SearchRunner& runner, std::stop_token stop,
                       const std::function<void(const std::string&)>& note);
    void runRacing(const search::Evaluator& evaluator, exec::WorkerPool& pool,
                   std::stop_token stop);
    // The estimated wall time of evaluating the classes not yet evaluated, from the mean time
    // of those that were (`evaluated`, the cache's); negative before any was.
    double exhaustiveSecondsLeft(const std::vector<search::CandidateEvaluation>& evaluated) const;
    void runCommand(const search::Evaluator& evaluator, exec::WorkerPool& pool,
                    const search::SearchEvents& events, std::stop_token stop,
                    const std::function<void(const std::string&)>& note);

    Experiment m_experiment;
    const logic::ExplanationSpace& m_space;
    search::EvaluationCache& m_cache;
    store::RunResult m_result;
    std::unique_ptr<store::RunRecorder> m_recorder;
    search::SearchEvents m_unstoredEvents; // the front end's events, without the storing
    std::chrono::steady_clock::time_point m_started;
    // The rollout evaluator itself (simulators), which racing scores with: the evaluator a run
    // is given may wrap it (the explorer's pausable one).
    std::shared_ptr<const search::SampledEvaluator> m_sampled;
    bool m_raced = false; // racing's evaluations are the finalists, not the cache's
    bool m_startsSideBySide = false;
};

} // namespace ltlens::run
