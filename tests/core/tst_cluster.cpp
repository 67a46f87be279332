// A job of several ranks in one process: rank 0's coordinator and worker ranks over in-memory
// channels, with the capture-the-flag evaluator of the paper's experiment and a fake one whose
// candidates can fail. The same protocol runs over MPI (tst_mpi).
#include "cluster/channel.h"
#include "cluster/coordinator.h"
#include "cluster/input_bundle.h"
#include "cluster/protocol.h"
#include "cluster/remote_evaluator.h"
#include "cluster/worker.h"
#include "exec/worker_pool.h"
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "search/run_setup.h"
#include "search/search_runner.h"
#include "util/errors.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <thread>

#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;
using namespace ltlens::cluster;

namespace {

const std::string kCtf = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";

bool sameBits(double a, double b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// Every number of two evaluations agrees to the bit, but the times, which belong to the process
// that computed them.
void requireSame(const search::CandidateEvaluation& a, const search::CandidateEvaluation& b)
{
    QCOMPARE(a.spec, b.spec);
    QVERIFY(a.key == b.key);
    const std::pair<double, double> numbers[] = {{a.wkl, b.wkl},
                                                 {a.utility, b.utility},
                                                 {a.expectedReturn, b.expectedReturn},
                                                 {a.goalProbability, b.goalProbability},
                                                 {a.trapProbability, b.trapProbability},
                                                 {a.meanLength, b.meanLength},
                                                 {a.targetSatisfaction, b.targetSatisfaction},
                                                 {a.uniformSatisfaction, b.uniformSatisfaction},
                                                 {a.entropy, b.entropy},
                                                 {a.temperature, b.temperature},
                                                 {a.gap, b.gap}};
    for (const auto& [x, y] : numbers)
        QVERIFY2(sameBits(x, y), qPrintable(QString("%1 against %2").arg(x).arg(y)));
    QCOMPARE(a.passedFilter, b.passedFilter);
    QCOMPARE(a.sweeps, b.sweeps);
    QCOMPARE(a.evaluatedStates, b.evaluatedStates);
    QCOMPARE(a.learner, b.learner);
    QCOMPARE(a.residuals, b.residuals);
}

// Scores a candidate by its spec's length; "F(psi_a) & G(!psi_b)" fails as bad input and
// "F(psi_b) & G(!psi_a)" as an internal error.
class FakeEvaluator final : public search::Evaluator {
public:
    search::CandidateEvaluation evaluate(const logic::Explanation& e,
                                         std::stop_token stop) const override
    {
        search::CandidateEvaluation r;
        r.canonical = logic::canonicalize(e);
        r.key = logic::canonicalKey(r.canonical);
        r.spec = logic::toReference(r.canonical, m_names);
        if (r.spec == "F(psi_a) & G(!psi_b)")
            throw InputError("policy.pt: forward: a NaN action");
        if (r.spec == "F(psi_b) & G(!psi_a)")
            throw std::logic_error("a broken invariant");
        if (r.spec == "F(psi_a) & G(psi_b)") { // slow: until stopped
            while (!stop.stop_requested())
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            throw Cancelled();
        }
        r.wkl = 1.0 / static_cast<double>(r.spec.size());
        r.utility = -r.wkl;
        r.passedFilter = true;
        r.residuals = {0.5f, 0.25f};
        return r;
    }
    search::StateBreakdown breakdown(const logic::Explanation&, std::stop_token) const override
    {
        return {};
    }
    const std::vector<std::string>& predicateNames() const override { return m_names; }

private:
    std::vector<std::string> m_names{"psi_a", "psi_b"};
};

const logic::PredicateSet kFakePredicates = logic::PredicateSet::fromNames({"psi_a", "psi_b"});

// A job of 1 + workers ranks whose workers evaluate with `evaluator` (or fail to set up with
// `setupError`), each with `threads` threads.
class Job {
public:
    Job(int workers, std::shared_ptr<const search::Evaluator> evaluator,
        logic::PredicateSet predicates, int threads = 2, std::string setupError = {},
        InputBundle bundle = {})
        : m_channels(localChannels(workers + 1))
    {
        if (bundle.program.empty())
            bundle.program = programIdentity();
        for (int r = 1; r <= workers; ++r)
            m_workers.emplace_back([this, r, evaluator, predicates, threads, setupError] {
                m_status[static_cast<size_t>(r)] =
                    serveCandidates(*m_channels[static_cast<size_t>(r)], [&](const InputBundle&) {
                        if (!setupError.empty() && r == 2)
                            throw InputError(setupError);
                        return WorkerSetup{evaluator, predicates, threads, {}, {}};
                    });
            });
        m_coordinator = std::make_unique<Coordinator>(m_channels[0], bundle, predicates.names());
    }
    ~Job() { end(0); }
    Coordinator& coordinator() { return *m_coordinator; }
    // Ends the job and returns the workers' statuses.
    std::vector<int> end(int status)
    {
        if (!m_workers.empty()) {
            m_coordinator.reset();
            endJob(*m_channels[0], status);
            m_workers.clear();
        }
        return {m_status.begin() + 1, m_status.begin() + static_cast<long>(m_channels.size())};
    }

private:
    std::vector<std::shared_ptr<Channel>> m_channels;
    std::vector<int> m_status = std::vector<int>(16, -1);
    std::vector<std::jthread> m_workers;
    std::unique_ptr<Coordinator> m_coordinator;
};

logic::Explanation fake(const char* spec)
{
    return logic::parseExplanation(spec, kFakePredicates);
}

} // namespace

class TstCluster : public QObject {
    Q_OBJECT
private slots:
    void evaluationsCrossTheWireBitForBit()
    {
        const Experiment ex = loadExperiment(kCtf);
        const auto setup = search::prepareRun(ex);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        for (size_t k = 0; k < 40; k += 7) {
            const auto local = setup.evaluator->evaluate(space.classes()[k].canonical);
            const auto back = evaluationFromWire(
                decode(encode(evaluationToWire(local, ex.predicates.names())), "test"),
                ex.predicates.names());
            requireSame(local, back);
            QCOMPARE(back.seconds, local.seconds);
        }
        search::CandidateEvaluation nan;
        nan.canonical = space.classes()[0].canonical;
        nan.key = logic::canonicalKey(nan.canonical);
        nan.spec = logic::toReference(nan.canonical, ex.predicates.names());
        nan.wkl = std::numeric_limits<double>::quiet_NaN();
        const auto back =
            evaluationFromWire(evaluationToWire(nan, ex.predicates.names()), ex.predicates.names());
        QVERIFY(std::isnan(back.wkl) && std::isnan(back.targetSatisfaction));
    }

    // The paper's search on two workers gives the traces and evaluations of one process, with
    // its starts side by side.
    void aSearchOnWorkersIsTheSearchOfOneProcess()
    {
        const Experiment ex = loadExperiment(kCtf, {"search.starts=4"});
        const auto setup = search::prepareRun(ex);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        const auto starts = search::drawStarts(space, ex.search.starts, ex.search.seed,
                                               ex.search.startDistribution);
        const auto options = search::localSearchOptions(ex);

        exec::WorkerPool localPool(2);
        search::EvaluationCache localCache;
        search::SearchRunner local(*setup.evaluator, localPool, localCache);
        const auto expected = local.runSearches(starts, options, {});

        Job job(2, setup.evaluator, ex.predicates, 1);
        job.coordinator().awaitWorkers({});
        QCOMPARE(job.coordinator().workerThreads(), 2);
        const RemoteEvaluator remote(*setup.evaluator, job.coordinator());
        exec::WorkerPool pool(job.coordinator().workerThreads());
        search::EvaluationCache cache;
        std::atomic<int> computed = 0;
        search::SearchEvents events;
        events.evaluationFinished = [&](int, const search::CandidateEvaluation&, bool cached) {
            computed += cached ? 0 : 1;
        };
        search::SearchRunner runner(remote, pool, cache, events);
        runner.setStartsSideBySide(true);
        const auto traces = runner.runSearches(starts, options, {});

        QCOMPARE(traces.size(), expected.size());
        for (size_t s = 0; s < traces.size(); ++s) {
            QVERIFY(traces[s].best == expected[s].best);
            QCOMPARE(traces[s].evaluated, expected[s].evaluated);
            QCOMPARE(traces[s].steps.size(), expected[s].steps.size());
            for (size_t k = 0; k < traces[s].steps.size(); ++k)
                QVERIFY(traces[s].steps[k].candidates == expected[s].steps[k].candidates);
        }
        // Every candidate once, though starts met on the same ones at the same time.
        QCOMPARE(computed.load(), localCache.size());
        const auto a = cache.ranked();
        const auto b = localCache.ranked();
        QCOMPARE(a.size(), b.size());
        for (size_t k = 0; k < a.size(); ++k)
            requireSame(a[k], b[k]);
        QCOMPARE(job.end(0), (std::vector<int>{0, 0}));
    }

    // Of two exact twins only the first goes to a worker; the second is its copy, and equals the
    // twin evaluated on its own.
    void twinsAreCopiedOnRankZero()
    {
        const Experiment ex = loadExperiment(kCtf);
        const auto setup = search::prepareRun(ex);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        std::map<std::string, logic::Explanation> seen;
        std::optional<std::pair<logic::Explanation, logic::Explanation>> twins;
        for (const auto& c : space.classes()) {
            const auto key = setup.evaluator->twinKey(c.canonical);
            QVERIFY(key);
            if (const auto it = seen.find(*key); it != seen.end()) {
                twins.emplace(it->second, c.canonical);
                break;
            }
            seen.emplace(*key, c.canonical);
        }
        QVERIFY(twins);
        Job job(2, setup.evaluator, ex.predicates, 1);
        job.coordinator().awaitWorkers({});
        const RemoteEvaluator remote(*setup.evaluator, job.coordinator());
        const auto first = remote.evaluate(twins->first);
        const auto second = remote.evaluate(twins->second);
        QCOMPARE(remote.twinsCopied(), 1);
        QCOMPARE(job.coordinator().answered(), 1);
        requireSame(second, setup.evaluator->evaluate(twins->second));
        QCOMPARE(second.wkl, first.wkl);
    }

    void aFailingCandidateNamesTheRankAndTheCandidate()
    {
        Job job(2, std::make_shared<FakeEvaluator>(), kFakePredicates);
        job.coordinator().awaitWorkers({});
        QCOMPARE(job.coordinator().evaluate(fake("F(!psi_a) & G(psi_b)"), {}).passedFilter, true);
        try {
            job.coordinator().evaluate(fake("F(psi_a) & G(!psi_b)"), {});
            QFAIL("no error");
        } catch (const InputError& e) {
            const QString line = e.what();
            QVERIFY2(line.contains(QRegularExpression("^rank [12], candidate F\\(psi_a\\) & "
                                                      "G\\(!psi_b\\): policy.pt: forward: a NaN "
                                                      "action$")),
                     qPrintable(line));
        }
        try {
            job.coordinator().evaluate(fake("F(psi_b) & G(!psi_a)"), {});
            QFAIL("no error");
        } catch (const InputError&) {
            QFAIL("an internal error became bad input");
        } catch (const std::runtime_error& e) {
            QVERIFY2(QString(e.what()).contains("candidate F(psi_b) & G(!psi_a): a broken "
                                                "invariant"),
                     e.what());
        }
        // The workers still serve after a failure.
        QCOMPARE(job.coordinator().evaluate(fake("F(psi_b) & G(psi_a)"), {}).residuals,
                 (std::vector<float>{0.5f, 0.25f}));
        QCOMPARE(job.end(2), (std::vector<int>{2, 2}));
    }

    void aStoppedEvaluationStopsOnItsWorker()
    {
        Job job(1, std::make_shared<FakeEvaluator>(), kFakePredicates, 1);
        job.coordinator().awaitWorkers({});
        std::stop_source stop;
        std::vector<std::string> running;
        std::jthread stopper([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            running = job.coordinator().inFlight();
            stop.request_stop();
        });
        QVERIFY_THROWS_EXCEPTION(
            Cancelled, job.coordinator().evaluate(fake("F(psi_a) & G(psi_b)"), stop.get_token()));
        stopper.join();
        QCOMPARE(running, std::vector<std::string>{"rank 1: F(psi_a) & G(psi_b)"});
        // The worker's only thread is free again once it has stopped.
        QCOMPARE(job.coordinator().evaluate(fake("F(psi_b) & G(psi_a)"), {}).passedFilter, true);
    }

    void aWorkerThatCannotSetUpEndsTheJob()
    {
        Job job(2, std::make_shared<FakeEvaluator>(), kFakePredicates, 1,
                "exp.json: learner.ppo.steps: expected an integer");
        try {
            job.coordinator().awaitWorkers({});
            QFAIL("no error");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()),
                     QString("rank 2: exp.json: learner.ppo.steps: expected an integer"));
        }
        QCOMPARE(job.end(2), (std::vector<int>{2, 2}));
    }

    void anotherProgramIsRefused()
    {
        InputBundle bundle;
        bundle.program = "0.0.1 0123456789abcdef";
        Job job(1, std::make_shared<FakeEvaluator>(), kFakePredicates, 1, {}, bundle);
        try {
            job.coordinator().awaitWorkers({});
            QFAIL("no error");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).startsWith("rank 1: its program differs from rank 0's"),
                     e.what());
        }
    }

    void bundlesCarryTheRunsFilesAndRefuseDamage()
    {
        const Experiment ex = loadExperiment(kCtf);
        const auto bundle = bundleOf(ex, std::nullopt);
        QVERIFY(!bundle.files.empty());
        QCOMPARE(bundle.files.front().role, std::string("experiment"));
        const auto back = bundleFromJson(decode(encode(toJson(bundle)), "test"));
        QCOMPARE(back.files.size(), bundle.files.size());
        QCOMPARE(back.files.front().bytes, bundle.files.front().bytes);
        QVERIFY(compareInputs(bundle.files, inputsOf(ex, std::nullopt)).empty());

        QTemporaryDir dir;
        stageBundle(back, dir.path().toStdString());
        const auto staged =
            loadExperiment(stagedPath(dir.path().toStdString(), bundle.files.front().path));
        QVERIFY(compareInputs(bundle.files, inputsOf(staged, std::nullopt)).empty());

        auto damaged = toJson(bundle);
        damaged["files"][0]["sha256"] = std::string(64, '0');
        QVERIFY_THROWS_EXCEPTION(InputError, bundleFromJson(damaged));

        auto other = inputsOf(ex, std::nullopt);
        other.front().sha256 = std::string(64, 'f');
        other.front().path = "/elsewhere/ctf_paper.json";
        const QString line = QString::fromStdString(compareInputs(bundle.files, other));
        QVERIFY2(line.startsWith("its experiment /elsewhere/ctf_paper.json differs from rank 0's"),
                 qPrintable(line));
    }
};

QTEST_GUILESS_MAIN(TstCluster)
#include "tst_cluster.moc"
