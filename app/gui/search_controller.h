#pragma once

#include "experiment/experiment.h"
#include "logic/space.h"
#include "search/run_setup.h"
#include "search/screen.h"
#include "search/search_runner.h"
#include "store/run_result.h"
#include "store/run_store.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <QObject>
#include <QString>

namespace ltlens::store {
class RunRecorder;
}

namespace ltlens::gui {

// Drives the core for the window. Lives in the GUI thread; every piece of work runs on its own
// threads (a driver thread plus the worker pool), and every core event comes back as a queued
// call, so the signals below are always emitted in the GUI thread.
class SearchController : public QObject {
    Q_OBJECT
public:
    explicit SearchController(QObject* parent = nullptr);
    ~SearchController() override; // cancels running work and joins

    // Loads on a worker thread; experimentLoaded or loadFailed follow. What is open stays open
    // until the new experiment is ready.
    void loadExperiment(const QString& path, const QString& policyOverride = {},
                        const std::vector<std::string>& overrides = {});
    bool isReady() const { return m_setup != nullptr; }
    bool isBusy() const { return m_busy; }
    const Experiment& experiment() const { return m_experiment; }
    QString experimentPath() const { return m_path; }
    // The policy file that replaces the experiment's target, when one was opened.
    const std::optional<std::filesystem::path>& policyOverride() const { return m_policy; }
    std::shared_ptr<const logic::ExplanationSpace> space() const { return m_space; }
    std::shared_ptr<const search::RunSetup> setup() const { return m_setup; }
    int threads() const { return m_threads; }

    void startSearch(int starts, std::uint64_t seed);
    void startExhaustive();
    // Every class evaluated, then the greedy search replayed from every start (result().landscape).
    void startLandscape();
    // Every class ranked by behavioural fidelity (search/screen.h), on the driver thread;
    // screenReady when done.
    void startScreen();
    // Holds the work: workers between candidates, and running trainings at their next
    // learning-curve point.
    void setPaused(bool paused);
    bool isPaused() const { return m_paused; }
    void cancel();

    // On-demand work, queued on the pool. evaluateSpec returns the job's id (-1 when no
    // experiment is ready); jobRunning, then jobFinished or jobFailed follow with that id.
    int evaluateSpec(const logic::Explanation& e);
    // Cancels one on-demand job, queued or running.
    void cancelJob(int id);
    // Computes the per-state breakdown of `e` on the pool; breakdownReady follows. A request for
    // another candidate cancels the one still queued or running (for an RL candidate a breakdown
    // is a whole training); a repeated request for the one being computed is ignored.
    void requestBreakdown(const logic::Explanation& e);
    // Breakdown jobs queued or running, cancelled ones included until they have stopped.
    int breakdownsInFlight() const { return *m_breakdownsInFlight; }

    std::optional<search::CandidateEvaluation> evaluation(const logic::CanonicalKey& key) const;
    std::vector<search::CandidateEvaluation> rankedEvaluations() const;
    // The last finished (or running) run, for exports.
    store::RunResult result() const;
    // Shows a finished run from a results.json without recomputing anything.
    void adoptResult(store::RunResult run);

    // With a store, searches and exhaustive runs re-use its evaluations of the open experiment's
    // inputs and write every new one into it (nullptr: no store). Only between runs.
    void setStore(std::shared_ptr<store::RunStore> runStore);
    std::shared_ptr<store::RunStore> runStore() const { return m_store; }

    // Loads what the last loadExperiment asked for again (after the user trusted a policy).
    void retryLastLoad();

signals:
    void experimentLoaded();
    void loadFailed(const QString& message);
    // The target policy's TorchScript code needs trust (policy::UntrustedCodeError): the window
    // asks about `problem`, and trusts the file or reports `message`.
    void untrustedPolicy(const QString& file, const QString& problem, const QString& message);
    void runStarted(const QString& kind, int total);
    void evaluationStarted(int start, const QString& spec);
    void evaluationFinished(int start, const ltlens::search::CandidateEvaluation& e, bool cached);
    // A running RL training's newest learning-curve point, a few a second per training
    // (`start` -1: a race's training); for an on-demand evaluation by its job id.
    void trainingProgressed(int start, const QString& spec, const ltlens::learn::TrainProgress& p);
    void jobTrainingProgressed(int id, const ltlens::learn::TrainProgress& p);
    // Screen's rows in rank order, each row's formula, and how the figures were made.
    void screenReady(const std::vector<ltlens::search::ScreenRow>& rows,
                     const std::vector<ltlens::logic::Explanation>& formulas, const QString& how);
    // An evaluation made outside a run (evaluateSpec, or the training behind a breakdown).
    void evaluatedOnDemand(const ltlens::search::CandidateEvaluation& e, bool cached);
    void stepFinished(int start, const ltlens::search::StepRecord& step,
                      const std::vector<ltlens::search::CandidateEvaluation>& candidates);
    void searchFinished(const ltlens::search::SearchTrace& trace);
    void runFinished(bool cancelled, double seconds);
    void breakdownReady(const ltlens::logic::CanonicalKey& key,
                        std::shared_ptr<const ltlens::search::StateBreakdown> breakdown);
    // A run failed: one line, and the details (a Python traceback) when the user's code failed.
    void failed(const QString& message, const QString& details);
    void jobRunning(int id);
    void jobFinished(int id, const ltlens::search::CandidateEvaluation& e, bool cached);
    void jobFailed(int id, const QString& message, bool cancelled);

private:
    void startEveryClass(const std::string& command);
    void holdWhilePaused() const;
    // SearchEvents::trainingProgress for a run: throttled, then posted to the GUI thread.
    std::function<void(int, const logic::Explanation&, const learn::TrainProgress&)>
    trainingReporter();
    class PausableEvaluator;
    void joinDriver();
    void stopWork();
    void runInDriver(const QString& kind, int total, std::function<void(std::stop_token)> work);
    // Runs `command` through the run pipeline on the driver thread, recorded in the open store
    // when it can be written; the answer goes into result().
    void runPipeline(const std::string& command, const Experiment& experiment,
                     search::SearchEvents events, std::stop_token stop);
    template <typename Fn>
    void post(Fn&& fn);
    // Runs `write` (a store write of on-demand work) when there is a store; a failure is
    // reported, and what was computed is kept in the session all the same. Worker threads.
    void keepInStore(const std::shared_ptr<store::RunStore>& runStore,
                     const std::function<void()>& write);

    Experiment m_experiment;
    QString m_path;
    std::shared_ptr<const logic::ExplanationSpace> m_space;
    std::shared_ptr<const search::RunSetup> m_setup;
    std::unique_ptr<PausableEvaluator> m_pausable;
    std::unique_ptr<exec::WorkerPool> m_pool;
    std::shared_ptr<search::EvaluationCache> m_cache;
    std::shared_ptr<store::RunStore> m_store;
    std::optional<store::EvaluationContext> m_context; // of the open experiment and target
    std::optional<std::filesystem::path> m_policy;     // the target policy override
    mutable std::mutex m_resultMutex;
    store::RunResult m_result;
    std::jthread m_driver;
    std::jthread m_loader;
    struct LoadRequest {
        QString path, policy;
        std::vector<std::string> overrides;
    } m_lastLoad;
    std::atomic<bool> m_busy{false};
    std::atomic<bool> m_paused{false};
    std::shared_ptr<std::atomic<bool>> m_alive = std::make_shared<std::atomic<bool>>(true);
    int m_threads = 2;
    int m_nextJob = 1;
    std::map<int, exec::JobHandle<int>> m_jobs; // on-demand jobs not yet finished (GUI thread)
    std::optional<logic::CanonicalKey> m_breakdownKey; // of the last requested breakdown
    std::optional<exec::JobHandle<int>> m_breakdownJob;
    std::shared_ptr<std::atomic<int>> m_breakdownsInFlight = std::make_shared<std::atomic<int>>(0);
};

} // namespace ltlens::gui
