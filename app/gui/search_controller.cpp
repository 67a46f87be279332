#include "search_controller.h"

#include "learn/rl/training_report.h"
#include "logic/printers.h"
#include "policy/policy_file.h"
#include "run/run_pipeline.h"
#include "store/run_recorder.h"
#include "util/errors.h"

#include <chrono>
#include <thread>
#include <unordered_map>

#include <QMetaObject>
#include <QPointer>

namespace ltlens::gui {

namespace {

// A Python environment's traceback, which the error box and the jobs panel show under its line.
QString detailsOf(const std::exception& e)
{
    const auto* user = dynamic_cast<const UserCodeError*>(&e);
    return user ? QString::fromStdString(user->details()) : QString();
}

} // namespace

// Waits while the window has paused the run; the wait ends on cancel too.
class SearchController::PausableEvaluator : public search::Evaluator {
public:
    PausableEvaluator(std::shared_ptr<const search::RunSetup> setup, std::atomic<bool>& paused)
        : m_setup(std::move(setup))
        , m_paused(paused)
    {}
    search::CandidateEvaluation evaluate(const logic::Explanation& e,
                                         std::stop_token stop) const override
    {
        while (m_paused && !stop.stop_requested())
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (stop.stop_requested())
            throw Cancelled();
        return m_setup->evaluator->evaluate(e, stop);
    }
    search::StateBreakdown breakdown(const logic::Explanation& e,
                                     std::stop_token stop) const override
    {
        return m_setup->evaluator->breakdown(e, stop);
    }
    const std::vector<std::string>& predicateNames() const override
    {
        return m_setup->evaluator->predicateNames();
    }

private:
    std::shared_ptr<const search::RunSetup> m_setup;
    std::atomic<bool>& m_paused;
};

SearchController::SearchController(QObject* parent)
    : QObject(parent)
    , m_threads(std::max(1u, std::thread::hardware_concurrency()))
{}

SearchController::~SearchController()
{
    *m_alive = false;
    stopWork(); // no signals from a dying controller
    joinDriver();
    if (m_loader.joinable())
        m_loader.join();
    m_pool.reset();
}

template <typename Fn>
void SearchController::post(Fn&& fn)
{
    // Queued onto the GUI thread; dropped once the controller is gone.
    QPointer<SearchController> self(this);
    auto alive = m_alive;
    QMetaObject::invokeMethod(
        this,
        [self, alive, fn = std::forward<Fn>(fn)]() mutable {
            if (self && *alive)
                fn();
        },
        Qt::QueuedConnection);
}

void SearchController::loadExperiment(const QString& path, const QString& policyOverride,
                                      const std::vector<std::string>& overrides)
{
    if (m_loader.joinable())
        m_loader.join();
    m_lastLoad = {path, policyOverride, overrides};
    const std::string file = path.toStdString();
    const std::string policy = policyOverride.toStdString();
    m_loader = std::jthread([this, file, policy, overrides, path](std::stop_token loaderStop) {
        try {
            Experiment ex = ltlens::loadExperiment(file, overrides);
            std::optional<std::filesystem::path> p;
            if (!policy.empty())
                p = policy;
            auto setup =
                std::make_shared<const search::RunSetup>(search::prepareRun(ex, p, loaderStop));
            const auto context = store::evaluationContext(ex, p);
            auto space = std::make_shared<const logic::ExplanationSpace>(ex.spaceOptions(),
                                                                         ex.predicates.names());
            post([this, ex = std::move(ex), setup, space, path, context, p]() mutable {
                if (m_busy) {
                    emit loadFailed(
                        tr("A run is in progress; cancel it before opening another experiment."));
                    return;
                }
                m_experiment = std::move(ex);
                m_path = path;
                m_setup = setup;
                m_space = space;
                m_pausable = std::make_unique<PausableEvaluator>(setup, m_paused);
                m_breakdownJob.reset(); // the old pool cancels it
                m_breakdownKey.reset();
                m_pool = std::make_unique<exec::WorkerPool>(m_threads,
                                                            exec::WorkerPool::Priority::Background);
                m_cache = std::make_shared<search::EvaluationCache>();
                m_context = context;
                m_policy = p;
                {
                    std::lock_guard lock(m_resultMutex);
                    m_result = store::newRunResult("search", m_experiment, setup->targetSpec,
                                                   setup->targetDescription, *space, m_threads);
                }
                emit experimentLoaded();
            });
        } catch (const policy::UntrustedCodeError& e) {
            const QString untrusted = QString::fromStdString(e.file());
            const QString problem = QString::fromStdString(e.problem());
            const QString message = QString::fromStdString(e.what());
            post([this, untrusted, problem, message] {
                emit untrustedPolicy(untrusted, problem, message);
            });
        } catch (const std::exception& e) {
            const QString message = QString::fromStdString(e.what());
            post([this, message] { emit loadFailed(message); });
        }
    });
}

void SearchController::retryLastLoad()
{
    const LoadRequest request = m_lastLoad;
    loadExperiment(request.path, request.policy, request.overrides);
}

void SearchController::joinDriver()
{
    if (m_driver.joinable()) {
        m_driver.request_stop();
        m_driver.join();
    }
}

void SearchController::runInDriver(const QString& kind, int total,
                                   std::function<void(std::stop_token)> work)
{
    if (!isReady() || m_busy)
        return;
    joinDriver();
    m_busy = true;
    m_paused = false;
    emit runStarted(kind, total);
    m_driver = std::jthread([this, work = std::move(work)](std::stop_token stop) {
        const auto start = std::chrono::steady_clock::now();
        bool cancelled = false;
        QString error;
        QString details;
        try {
            work(stop);
        } catch (const Cancelled&) {
            cancelled = true;
        } catch (const std::exception& e) {
            error = QString::fromStdString(e.what());
            details = detailsOf(e);
        }
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        post([this, cancelled, seconds, error, details] {
            m_busy = false;
            {
                std::lock_guard lock(m_resultMutex);
                m_result.wallSeconds = seconds;
            }
            if (!error.isEmpty())
                emit failed(error, details);
            emit runFinished(cancelled || !error.isEmpty(), seconds);
        });
    });
}

namespace {

std::vector<search::CandidateEvaluation> lookup(const search::EvaluationCache& cache,
                                                const std::vector<logic::CanonicalKey>& keys)
{
    std::vector<search::CandidateEvaluation> out;
    for (const auto& k : keys)
        if (auto e = cache.find(k))
            out.push_back(*e);
    return out;
}

// A PPO training reports after every update, several times a second per job; the jobs panel
// needs a few, and each one queues a repaint on the GUI thread. The last point of a training
// always goes through, so a row ends at its total steps. Called from the pool's threads.
class TrainingThrottle {
public:
    bool pass(const std::string& training, const learn::TrainProgress& p)
    {
        const auto now = std::chrono::steady_clock::now();
        std::lock_guard lock(m_mutex);
        auto& last = m_last[training];
        if (p.steps < p.totalSteps && now - last < kInterval)
            return false;
        last = now;
        return true;
    }

private:
    static constexpr std::chrono::milliseconds kInterval{250};
    std::mutex m_mutex;
    std::unordered_map<std::string, std::chrono::steady_clock::time_point> m_last;
};

} // namespace

void SearchController::startSearch(int starts, std::uint64_t seed)
{
    if (!isReady())
        return;
    auto cache = m_cache;
    {
        std::lock_guard lock(m_resultMutex);
        m_result.command = "search";
        m_result.searches.clear();
        m_result.landscape.reset();
    }
    runInDriver("search", 0, [=, this](std::stop_token stop) {
        search::SearchEvents events;
        events.evaluationStarted = [this](int start, const logic::Explanation& e) {
            const QString spec = QString::fromStdString(
                logic::canonicalString(e, m_setup->evaluator->predicateNames()));
            post([this, start, spec] { emit evaluationStarted(start, spec); });
        };
        events.evaluationFinished = [this](int start, const search::CandidateEvaluation& e,
                                           bool cached) {
            post([this, start, e, cached] { emit evaluationFinished(start, e, cached); });
        };
        events.stepFinished = [this, cache](const search::SearchTrace& trace,
                                            const search::StepRecord& step) {
            auto candidates = lookup(*cache, step.candidates);
            const int start = trace.start;
            post([this, start, step, candidates] { emit stepFinished(start, step, candidates); });
        };
        events.searchFinished = [this](const search::SearchTrace& trace) {
            {
                std::lock_guard lock(m_resultMutex);
                m_result.searches.push_back(trace);
            }
            post([this, trace] { emit searchFinished(trace); });
        };
        Experiment runExperiment = m_experiment;
        runExperiment.search.starts = starts;
        runExperiment.search.seed = seed;
        runPipeline("search", runExperiment, std::move(events), stop);
    });
}

void SearchController::startExhaustive()
{
    startEveryClass("exhaustive");
}

void SearchController::startLandscape()
{
    startEveryClass("landscape");
}

void SearchController::startEveryClass(const std::string& command)
{
    if (!isReady())
        return;
    const int classes = m_space->classCount();
    {
        std::lock_guard lock(m_resultMutex);
        m_result.command = command;
        m_result.searches.clear();
        m_result.landscape.reset();
    }
    runInDriver(QString::fromStdString(command), classes, [this, command](std::stop_token stop) {
        search::SearchEvents events;
        events.evaluationFinished = [this](int start, const search::CandidateEvaluation& e,
                                           bool cached) {
            post([this, start, e, cached] { emit evaluationFinished(start, e, cached); });
        };
        runPipeline(command, m_experiment, std::move(events), stop);
    });
}

void SearchController::startScreen()
{
    if (!isReady())
        return;
    runInDriver("screen", 0, [this](std::stop_token) {
        auto [rows, how] = search::screen(*m_setup->evaluator, m_experiment, *m_space, *m_pool);
        std::vector<logic::Explanation> formulas;
        for (const auto& row : rows)
            formulas.push_back(
                m_space->classes()[static_cast<size_t>(m_space->classIndex(row.key).value())]
                    .canonical);
        post([this, rows = std::move(rows), formulas, how = QString::fromStdString(how)] {
            emit screenReady(rows, formulas, how);
        });
    });
}

void SearchController::setStore(std::shared_ptr<store::RunStore> runStore)
{
    if (m_busy)
        return;
    m_store = std::move(runStore);
    if (!m_store && m_cache)
        m_cache->setFallback({});
}

void SearchController::runPipeline(const std::string& command, const Experiment& experiment,
                                   search::SearchEvents events, std::stop_token stop)
{
    {
        std::lock_guard lock(m_resultMutex);
        m_result.raceRounds.clear();
        m_result.raceEliminated.clear();
    }
    events.trainingProgress = trainingReporter();
    run::RunPipeline pipeline(command, experiment, *m_setup, *m_space, m_threads, *m_cache);
    // A read-only store is browsed, not written: the run is not recorded.
    if (m_store && m_context && !m_store->readOnly())
        pipeline.recordIn(m_store, *m_context);
    pipeline.execute(*m_pausable, *m_pool, std::move(events), stop);
    pipeline.finish();
    std::lock_guard lock(m_resultMutex);
    m_result.evaluations = pipeline.result().evaluations;
    m_result.answer = pipeline.result().answer;
    m_result.strategy = pipeline.result().strategy;
    m_result.raceRounds = pipeline.result().raceRounds;
    m_result.raceEliminated = pipeline.result().raceEliminated;
    m_result.landscape = pipeline.result().landscape;
}

std::function<void(int, const logic::Explanation&, const learn::TrainProgress&)>
SearchController::trainingReporter()
{
    auto throttle = std::make_shared<TrainingThrottle>();
    const auto names = m_setup->evaluator->predicateNames();
    return [this, throttle, names](int start, const logic::Explanation& e,
                                   const learn::TrainProgress& p) {
        holdWhilePaused();
        const std::string spec = logic::canonicalString(e, names);
        if (!throttle->pass(std::to_string(start) + '|' + spec, p))
            return;
        post([this, start, spec = QString::fromStdString(spec), p] {
            emit trainingProgressed(start, spec, p);
        });
    };
}

void SearchController::holdWhilePaused() const
{
    // Called from a training's progress report, between two of its updates: a paused run's
    // trainings stop there (cancel unpauses first), and go on unchanged when resumed.
    while (m_paused)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
}

void SearchController::setPaused(bool paused)
{
    m_paused = paused;
}

void SearchController::cancel()
{
    stopWork();
    // Queued on-demand jobs never run once cancelled, so they are reported here.
    auto jobs = std::move(m_jobs);
    m_jobs.clear();
    for (const auto& [id, handle] : jobs)
        emit jobFailed(id, tr("cancelled"), true);
    // The breakdown was cancelled with the rest: a new request for it must start it again.
    m_breakdownJob.reset();
    m_breakdownKey.reset();
}

void SearchController::stopWork()
{
    m_paused = false;
    if (m_driver.joinable())
        m_driver.request_stop();
    if (m_pool)
        m_pool->cancelAll();
}

int SearchController::evaluateSpec(const logic::Explanation& e)
{
    if (!isReady())
        return -1;
    auto setup = m_setup;
    auto cache = m_cache;
    auto runStore = m_context ? m_store : nullptr;
    auto context = m_context;
    const auto names = m_experiment.predicates.names();
    const int id = m_nextJob++;
    m_jobs[id] = m_pool->submit(
        [this, setup, cache, runStore, context, names, e, id](const exec::JobContext& ctx) {
            post([this, id] { emit jobRunning(id); });
            try {
                const auto key = logic::canonicalKey(e);
                auto r = cache->find(key);
                const bool cached = r.has_value();
                if (!r) {
                    auto throttle = std::make_shared<TrainingThrottle>();
                    const learn::TrainingReportScope report(
                        [this, throttle, id](const learn::TrainProgress& p) {
                            holdWhilePaused();
                            if (throttle->pass({}, p))
                                post([this, id, p] { emit jobTrainingProgressed(id, p); });
                        });
                    r = setup->evaluator->evaluate(e, ctx.stopToken());
                    cache->insert(*r);
                    keepInStore(runStore, [&] { runStore->keepEvaluation(*context, *r, names); });
                }
                const auto value = *r;
                post([this, value, cached, id] {
                    m_jobs.erase(id);
                    emit jobFinished(id, value, cached);
                    emit evaluatedOnDemand(value, cached);
                });
            } catch (const Cancelled&) {
                post([this, id] {
                    m_jobs.erase(id);
                    emit jobFailed(id, tr("cancelled"), true);
                });
            } catch (const std::exception& ex) {
                QString message = QString::fromStdString(ex.what());
                // The jobs panel shows a Python environment's traceback under its one line.
                if (const QString details = detailsOf(ex); !details.isEmpty())
                    message += "\n\n" + details;
                post([this, message, id] {
                    m_jobs.erase(id);
                    emit jobFailed(id, message, false);
                    emit failed(message, {});
                });
            }
            return 0;
        });
    return id;
}

void SearchController::cancelJob(int id)
{
    const auto it = m_jobs.find(id);
    if (it == m_jobs.end())
        return;
    it->second.cancel();
    // A job cancelled before it starts never runs, so nothing else would report it.
    m_jobs.erase(it);
    emit jobFailed(id, tr("cancelled"), true);
}

void SearchController::keepInStore(const std::shared_ptr<store::RunStore>& runStore,
                                   const std::function<void()>& write)
{
    if (!runStore || runStore->readOnly())
        return;
    try {
        write();
    } catch (const std::exception& ex) {
        // What was computed is still shown; only keeping it failed.
        const QString message = tr("Not kept in the run store: %1").arg(ex.what());
        post([this, message] { emit failed(message, {}); });
    }
}

namespace {

// Counts a job from its submission until the pool drops it, whether it ran or was cancelled in
// the queue (the pool destroys a job's function either way).
class InFlight {
public:
    explicit InFlight(std::shared_ptr<std::atomic<int>> count)
        : m_count(std::move(count))
    {
        ++*m_count;
    }
    ~InFlight() { --*m_count; }
    InFlight(const InFlight&) = delete;
    InFlight& operator=(const InFlight&) = delete;

private:
    std::shared_ptr<std::atomic<int>> m_count;
};

} // namespace

void SearchController::requestBreakdown(const logic::Explanation& e)
{
    if (!isReady())
        return;
    const auto key = logic::canonicalKey(e);
    if (m_breakdownJob && !m_breakdownJob->ready() && m_breakdownKey == key)
        return;
    if (m_breakdownJob)
        m_breakdownJob->cancel();
    m_breakdownKey = key;
    auto setup = m_setup;
    auto cache = m_cache;
    // With a store, a breakdown computed once (for an RL candidate: a whole training) is kept.
    auto runStore = m_context ? m_store : nullptr;
    auto context = m_context;
    const auto names = m_experiment.predicates.names();
    auto inFlight = std::make_shared<InFlight>(m_breakdownsInFlight);
    bool raced = false; // a race's finalist keeps its replicates in the table and inspector
    {
        std::lock_guard lock(m_resultMutex);
        raced = !m_result.raceRounds.empty();
    }
    m_breakdownJob = m_pool->submit([this, setup, cache, e, key, runStore, context, names, inFlight,
                                     raced](const exec::JobContext& ctx) {
        try {
            std::optional<search::StateBreakdown> stored;
            if (runStore)
                stored = runStore->breakdown(*context, key);
            std::optional<search::CandidateEvaluation> scored;
            if (!stored) {
                stored = setup->evaluator->breakdown(e, ctx.stopToken());
                // The training behind an RL breakdown scored the candidate too: keep that
                // score, so the inspector and the results table show it without a second
                // training.
                if (stored->evaluation && cache && !cache->find(key) && !raced) {
                    scored = *stored->evaluation;
                    cache->insert(*scored);
                }
                // The store keeps a breakdown only of a candidate it holds the evaluation of.
                keepInStore(runStore, [&] {
                    if (stored->evaluation)
                        runStore->keepEvaluation(*context, *stored->evaluation, names);
                    runStore->saveBreakdown(*context, key, *stored);
                });
            }
            auto b = std::make_shared<const search::StateBreakdown>(std::move(*stored));
            post([this, setup, key, b, scored] {
                if (setup != m_setup)
                    return; // computed for an experiment that is no longer open
                if (scored)
                    emit evaluatedOnDemand(*scored, false);
                emit breakdownReady(key, b);
            });
        } catch (const Cancelled&) {
            // Superseded by another selection, or the run was cancelled: nothing to report.
        } catch (const std::exception& ex) {
            const QString message = QString::fromStdString(ex.what());
            const QString details = detailsOf(ex);
            post([this, message, details] { emit failed(message, details); });
        }
        return 0;
    });
}

std::optional<search::CandidateEvaluation>
SearchController::evaluation(const logic::CanonicalKey& key) const
{
    {
        // A race's finalists live in its result, not in the cache.
        std::lock_guard lock(m_resultMutex);
        if (!m_result.raceRounds.empty())
            for (const auto& e : m_result.evaluations)
                if (e.key == key)
                    return e;
    }
    if (!m_cache)
        return std::nullopt;
    return m_cache->find(key);
}

std::vector<search::CandidateEvaluation> SearchController::rankedEvaluations() const
{
    return m_cache ? m_cache->ranked() : std::vector<search::CandidateEvaluation>{};
}

store::RunResult SearchController::result() const
{
    std::lock_guard lock(m_resultMutex);
    store::RunResult r = m_result;
    // A race's finalists are its evaluations; the cache holds none of its trainings.
    if (m_cache && r.raceRounds.empty()) {
        r.evaluations = m_cache->ranked();
        r.answer = search::answerOf(r.evaluations, m_experiment.evaluation.nearTieTolerance);
    }
    return r;
}

void SearchController::adoptResult(store::RunResult run)
{
    if (m_cache)
        for (const auto& e : run.evaluations)
            m_cache->insert(e);
    std::lock_guard lock(m_resultMutex);
    m_result = std::move(run);
}

} // namespace ltlens::gui
