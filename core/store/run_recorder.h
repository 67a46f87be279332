#pragma once

#include "run_store.h"
#include "search/racing.h"
#include "search/search_runner.h"

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace ltlens::store {

// Connects one run to a store: the run's cache is served from the stored evaluations of its
// context, every evaluation it computes is committed the moment it finishes, and each search
// step saves the trace so far. Before computing a candidate the run claims it in the store, so
// that processes sharing the store compute each candidate once (a claim another process holds
// is waited for). Used by the CLI and the GUI alike.
class RunRecorder {
public:
    // How long a claim lasts unless renewed; a process that is killed loses its claims after it.
    static constexpr int kLeaseSeconds = 45;

    // `base` is the run's newRunResult(). Takes up an unfinished run with the same inputs.
    RunRecorder(std::shared_ptr<RunStore> store, const RunResult& base,
                const EvaluationContext& context, const std::string& runHash);
    ~RunRecorder(); // releases the claims this run still holds
    RunRecorder(const RunRecorder&) = delete;
    RunRecorder& operator=(const RunRecorder&) = delete;

    // Serves `cache` from the store. Call before the run starts.
    void attach(search::EvaluationCache& cache);
    // `events` with storing added in front of each callback.
    search::SearchEvents wrap(search::SearchEvents events, const search::EvaluationCache& cache);
    // A race's phases (search.strategy = racing), kept under the run's context with the learner
    // hash extended by the steps and replicates, so that no other run takes them for its
    // evaluations; a resumed race recalls them. The run lists only its finalists
    // (linkFinalists), each at the full budget `steps` with its replicates.
    search::RacePhases racePhases();
    void linkFinalists(const std::vector<search::CandidateEvaluation>& finalists,
                       std::int64_t steps);

    // Records every candidate in `cache` as part of the run, and its status.
    void finish(const search::EvaluationCache& cache, RunStatus status, double wallSeconds,
                const std::optional<search::Landscape>& landscape = std::nullopt);

    std::int64_t runId() const { return m_run.id; }
    bool resumed() const { return m_run.resumed; }
    int storedAtStart() const { return m_storedAtStart; } // evaluations of this context
    int computed() const { return m_computed; }           // evaluations this process added
    const RunStore& store() const { return *m_store; }

private:
    void saveTrace(const search::SearchTrace& trace, bool finished,
                   const search::EvaluationCache& cache);
    std::optional<search::SourcedEvaluation> obtain(const logic::CanonicalKey& key, bool mayDefer,
                                                    std::stop_token stop,
                                                    const search::ComputeEvaluation& compute);
    void renewWhileRunning(std::stop_token stop);
    EvaluationContext phaseContext(std::int64_t steps, int replicates) const;

    std::shared_ptr<RunStore> m_store;
    EvaluationContext m_context;
    std::vector<std::string> m_names;
    int m_spaceClasses = 0;
    std::optional<logic::CanonicalKey> m_target;
    RunStore::RunHandle m_run;
    using Stored = std::unordered_map<logic::CanonicalKey, search::CandidateEvaluation,
                                      logic::CanonicalKeyHash>;
    std::shared_ptr<const Stored> m_stored;
    int m_storedAtStart = 0;
    std::atomic<int> m_computed{0};
    std::string m_owner; // this process and run, in claims
    std::jthread m_renewer;
};

} // namespace ltlens::store
