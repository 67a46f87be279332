// The run store: round trips, re-use keys, resumption, and every way a store file can be bad.
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "store/run_json.h"
#include "store/run_recorder.h"
#include "store/run_store.h"
#include "util/errors.h"
#include "util/sha256.h"

#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include <QTemporaryDir>
#include <QtTest>

#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace ltlens;
using store::RunStore;
using store::StoreError;

namespace {

const char* const kTinyMap = LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt";
const std::vector<std::string> kNames = {"psi_ba_ra", "psi_ba_rf", "psi_ba_bt", "psi_ra_bf"};
const char* const kSpecs[] = {
    "F(psi_ba_rf) & G(!psi_ba_ra)",
    "F(psi_ba_rf&!psi_ra_bf) & G(!psi_ba_ra|psi_ba_bt)",
    "F(psi_ba_bt) & G(!psi_ra_bf)",
    "F(psi_ra_bf) & G(psi_ba_ra)",
};

std::string experimentText(double threshold = 1.5, double temperature = 0.003)
{
    const nlohmann::json j = {
        {"name", "tiny"},
        {"environment", {{"type", "ctf"}, {"map", kTinyMap}}},
        {"predicates",
         {{{"name", "psi_ba_ra"}, {"feature", "d_ba_ra"}, {"threshold", threshold}},
          {{"name", "psi_ba_rf"}, {"feature", "d_ba_rf"}, {"threshold", 1.0}},
          {{"name", "psi_ba_bt"}, {"feature", "d_ba_bt"}, {"threshold", 1.0}},
          {{"name", "psi_ra_bf"}, {"feature", "d_ra_bf"}, {"threshold", 1.0}}}},
        {"target", {{"spec", "F(psi_ba_rf) & G(!psi_ba_ra)"}}},
        {"learner", {{"type", "soft-vi"}, {"temperature", temperature}}},
    };
    return j.dump();
}

Experiment experiment(double threshold = 1.5, double temperature = 0.003)
{
    return parseExperiment(experimentText(threshold, temperature), "tiny.json");
}

search::CandidateEvaluation evaluation(const std::string& spec, double wkl, bool passed = true)
{
    search::CandidateEvaluation e;
    e.canonical =
        logic::canonicalize(logic::parseExplanation(spec, logic::PredicateSet::fromNames(kNames)));
    e.key = logic::canonicalKey(e.canonical);
    e.spec = logic::toReference(e.canonical, kNames);
    e.wkl = wkl;
    e.utility = -wkl;
    e.expectedReturn = passed ? 0.9 : 0.01;
    e.passedFilter = passed;
    e.entropy = 0.25;
    e.sweeps = 321;
    e.learner = "soft-vi";
    e.temperature = 0.003;
    e.seconds = 0.0125;
    e.solveSeconds = 0.01;
    e.residuals = {1.0f, 0.1f, 0.01f};
    return e;
}

store::RunResult baseRun(const Experiment& ex, const std::string& command = "search")
{
    const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
    return store::newRunResult(command, ex, std::nullopt, "spec F(psi_ba_rf) & G(!psi_ba_ra)",
                               space, 2);
}

std::string fileBytes(const QString& path)
{
    std::ifstream in(path.toStdString(), std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeBytes(const QString& path, const std::string& bytes)
{
    std::ofstream out(path.toStdString(), std::ios::binary | std::ios::trunc);
    out << bytes;
}

void rawSql(const QString& path, const char* sql)
{
    sqlite3* db = nullptr;
    QCOMPARE(sqlite3_open(path.toUtf8().constData(), &db), SQLITE_OK);
    char* error = nullptr;
    const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &error);
    const QString message = error ? error : "";
    sqlite3_free(error);
    sqlite3_close(db);
    QVERIFY2(rc == SQLITE_OK, qPrintable(message));
}

// The store's message, or "" when it did not throw.
QString openError(const QString& path)
{
    try {
        RunStore st(path.toStdString());
        return {};
    } catch (const StoreError& e) {
        return e.what();
    }
}

// A store with one finished run: two evaluations, one trace, one breakdown and a landscape
// column, for tests that damage one row each.
std::int64_t writeOneRun(const QString& file)
{
    const auto ex = experiment();
    const auto ctx = store::evaluationContext(ex);
    RunStore st(file.toStdString());
    const auto run = st.beginRun(baseRun(ex), ctx, "h");
    const auto e0 = evaluation(kSpecs[0], 0.5);
    const auto e1 = evaluation(kSpecs[1], 0.1);
    st.addEvaluation(run.id, ctx, e0, kNames);
    st.addEvaluation(run.id, ctx, e1, kNames);
    search::SearchTrace t;
    t.startNode = e0.canonical;
    t.final = e1.canonical;
    t.best = e1.key;
    const store::EvaluationLookup lookup = [&](const logic::CanonicalKey& k) {
        return k == e0.key ? &e0 : (k == e1.key ? &e1 : nullptr);
    };
    st.saveTrace(run.id, 0, 0, true, store::traceJson(t, lookup, kNames, 1408, {}).dump());
    search::StateBreakdown b;
    b.states = {1};
    b.weight = {1.0};
    b.kl = {0.5};
    b.contribution = {0.5};
    b.targetProbabilities = {{1.0}};
    b.candidateProbabilities = {{1.0}};
    st.saveBreakdown(ctx, e0.key, b);
    st.finishRun(run.id, store::RunStatus::Finished, 1.0);
    return run.id;
}

// What loading the run, its evaluations and its breakdown says, joined by " | " ("" for none).
QString loadErrors(const QString& file, std::int64_t run)
{
    const auto ex = experiment();
    const auto ctx = store::evaluationContext(ex);
    RunStore st(file.toStdString());
    QStringList errors;
    const auto attempt = [&](const std::function<void()>& f) {
        try {
            f();
        } catch (const InputError& e) {
            errors << e.what();
        }
    };
    attempt([&] { st.loadRun(run); });
    attempt([&] { st.evaluations(ctx, kNames); });
    attempt([&] { st.breakdown(ctx, evaluation(kSpecs[0], 0).key); });
    return errors.join(" | ");
}

// Runs `f` as user "nobody" in a child process when the test runs as root (root may write any
// file, so a read-only file means nothing to it), else here; returns what `f` returned.
QString asUnprivileged(const std::function<QString()>& f)
{
    if (geteuid() != 0)
        return f();
    int fds[2];
    if (pipe(fds) != 0)
        return "pipe failed";
    const pid_t child = fork();
    if (child == 0) {
        close(fds[0]);
        if (setgid(65534) != 0 || setuid(65534) != 0)
            _exit(3);
        const QByteArray m = f().toUtf8();
        if (write(fds[1], m.constData(), size_t(m.size())) < 0)
            _exit(4);
        _exit(0);
    }
    close(fds[1]);
    char buf[1024];
    ssize_t n = 0;
    QByteArray got;
    while ((n = read(fds[0], buf, sizeof buf)) > 0)
        got.append(buf, n);
    close(fds[0]);
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return "the child could not run";
    return QString::fromUtf8(got);
}

// What a read-only open of the store lists and loads: "runs N, run 1: E evaluations", or the
// error.
QString readOnlyView(const QString& file)
{
    try {
        store::StoreOptions ro;
        ro.readOnly = true;
        const RunStore st(file.toStdString(), ro);
        const auto runs = st.runs();
        const auto run = st.loadRun(1);
        return QString("runs %1, run 1: %2 evaluations")
            .arg(runs.size())
            .arg(run.evaluations.size());
    } catch (const std::exception& e) {
        return e.what();
    }
}

bool hasWalOrShm(const QString& file)
{
    return QFile::exists(file + "-wal") || QFile::exists(file + "-shm");
}

} // namespace

class TstRunStore : public QObject {
    Q_OBJECT
private slots:
    void sha256MatchesTheStandardVectors()
    {
        QCOMPARE(sha256Hex(""),
                 std::string("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"));
        QCOMPARE(sha256Hex("abc"),
                 std::string("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"));
        QCOMPARE(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
                 std::string("248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"));
        QCOMPARE(sha256Hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmn"
                           "opjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
                 std::string("cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1"));
        const std::string millionA =
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";
        QCOMPARE(sha256Hex(std::string(1000000, 'a')), millionA);
        QTemporaryDir dir;
        const QString file = dir.filePath("abc.txt");
        writeBytes(file, "abc");
        QCOMPARE(sha256OfFile(file.toStdString()),
                 std::string("ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"));
        // Larger than the read buffer, so the file is hashed in pieces.
        const QString large = dir.filePath("a.txt");
        writeBytes(large, std::string(1000000, 'a'));
        QCOMPARE(sha256OfFile(large.toStdString()), millionA);
        const QString empty = dir.filePath("empty.txt");
        writeBytes(empty, "");
        QCOMPARE(sha256OfFile(empty.toStdString()), sha256Hex(""));
        QVERIFY_THROWS_EXCEPTION(InputError, sha256OfFile(dir.filePath("missing").toStdString()));
    }

    // The explorer opens a store by its content, whatever its name.
    void aStoreIsRecognisedByItsContent()
    {
        QTemporaryDir dir;
        const QString renamed = dir.filePath("runs.sqlite");
        {
            store::RunStore st(renamed.toStdString());
        }
        QVERIFY(store::isSqliteFile(renamed.toStdString()));
        QVERIFY(!store::isSqliteFile(LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json"));
        QVERIFY(!store::isSqliteFile(dir.filePath("missing.db").toStdString()));
        writeBytes(dir.filePath("short"), "SQLite");
        QVERIFY(!store::isSqliteFile(dir.filePath("short").toStdString()));
    }

    void contextChangesWithEveryInputThatMatters()
    {
        const auto base = store::evaluationContext(experiment());
        QCOMPARE(store::evaluationContext(experiment()), base);
        QVERIFY(store::evaluationContext(experiment(1.2)).contextHash != base.contextHash);
        const auto hotter = store::evaluationContext(experiment(1.5, 0.01));
        QVERIFY(hotter.learnerHash != base.learnerHash);
        QCOMPARE(hotter.contextHash, base.contextHash);
        // Soft VI has no seed: changing learner.seed keeps its evaluations.
        auto seeded = experiment();
        seeded.learner.seed = 7;
        QCOMPARE(store::evaluationContext(seeded), base);
        // A policy file is identified by its contents.
        QTemporaryDir dir;
        const QString policy = dir.filePath("p.pt");
        writeBytes(policy, "one");
        const auto a = store::evaluationContext(experiment(), policy.toStdString());
        writeBytes(policy, "two");
        const auto b = store::evaluationContext(experiment(), policy.toStdString());
        QVERIFY(a.targetHash != b.targetHash);
        QVERIFY(a.targetHash != base.targetHash);
        // The near-tie band changes the report, not an evaluation.
        auto ties = experiment();
        ties.evaluation.nearTieTolerance = 0.5;
        QCOMPARE(store::evaluationContext(ties), base);
        QVERIFY(store::runHash("search", experiment(), base) !=
                store::runHash("exhaustive", experiment(), base));
        auto starts = experiment();
        starts.search.starts = 3;
        QVERIFY(store::runHash("search", starts, base) !=
                store::runHash("search", experiment(), base));
    }

    void anOldExperimentKeepsItsContextHash()
    {
        // Written by ltlens before predicates had a comparison: stores of '<' experiments must
        // keep serving their evaluations. A method version bump changes it on purpose.
        const std::string before =
            "36f9fe79f1b17a8110e761275155f4c7598c6633f38ad5066c1c01d8b2e73084";
        QCOMPARE(store::evaluationContext(experiment()).contextHash, before);
        auto explicitLess = nlohmann::json::parse(experimentText());
        explicitLess["predicates"][0]["comparison"] = "<";
        QCOMPARE(
            store::evaluationContext(parseExperiment(explicitLess.dump(), "tiny.json")).contextHash,
            before);
        auto greater = explicitLess;
        greater["predicates"][0]["comparison"] = ">";
        const auto flipped = store::evaluationContext(parseExperiment(greater.dump(), "tiny.json"));
        QVERIFY(flipped.contextHash != before);
        QCOMPARE(flipped.learnerHash, store::evaluationContext(experiment()).learnerHash);
    }

    void evaluationsTracesAndRunsRoundTrip()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        const auto base = baseRun(ex);
        std::int64_t id = 0;
        {
            RunStore st(file.toStdString());
            QCOMPARE(st.schemaVersion(), RunStore::kSchemaVersion);
            const auto run = st.beginRun(base, ctx, "hash-1");
            QVERIFY(!run.resumed);
            id = run.id;
            st.addEvaluation(id, ctx, evaluation(kSpecs[0], 0.5), kNames);
            auto replicated = evaluation(kSpecs[1], 0.1);
            replicated.replicateWkl = {0.3, 0.1};
            replicated.replicateEntropy = {0.5, 0.4};
            replicated.keptReplicate = 1;
            st.addEvaluation(id, ctx, replicated, kNames);
            st.addEvaluation(id, ctx, evaluation(kSpecs[2], 0.05, false), kNames);
            search::SearchTrace t;
            t.start = 0;
            t.startNode = evaluation(kSpecs[0], 0).canonical;
            t.final = evaluation(kSpecs[1], 0).canonical;
            t.best = evaluation(kSpecs[1], 0).key;
            t.evaluated = 2;
            t.iterations = 1;
            search::StepRecord step;
            step.iteration = 1;
            step.node = t.startNode;
            step.candidates = {evaluation(kSpecs[0], 0).key, evaluation(kSpecs[1], 0).key};
            t.steps.push_back(step);
            const auto e0 = evaluation(kSpecs[0], 0.5);
            const auto e1 = evaluation(kSpecs[1], 0.1);
            const store::EvaluationLookup lookup = [&](const logic::CanonicalKey& k) {
                return k == e0.key ? &e0 : (k == e1.key ? &e1 : nullptr);
            };
            st.saveTrace(id, 0, 1, true,
                         store::traceJson(t, lookup, kNames, 1408, std::nullopt).dump());
            st.finishRun(id, store::RunStatus::Finished, 4.5);
        }
        RunStore st(file.toStdString());
        const auto stored = st.evaluations(ctx, kNames);
        QCOMPARE(stored.size(), size_t(3));
        const auto& back = stored.at(evaluation(kSpecs[1], 0).key);
        QCOMPARE(back.wkl, 0.1);
        QCOMPARE(back.sweeps, 321);
        QCOMPARE(back.solveSeconds, 0.01);
        QCOMPARE(back.residuals, (std::vector<float>{1.0f, 0.1f, 0.01f}));
        QCOMPARE(back.replicateWkl, (std::vector<double>{0.3, 0.1}));
        QCOMPARE(back.replicateEntropy, (std::vector<double>{0.5, 0.4}));
        QCOMPARE(back.keptReplicate, 1);
        QVERIFY(stored.at(evaluation(kSpecs[0], 0).key).replicateWkl.empty());
        // Another context sees none of them.
        QVERIFY(st.evaluations(store::evaluationContext(experiment(1.2)), kNames).empty());

        const auto runs = st.runs();
        QCOMPARE(runs.size(), size_t(1));
        QCOMPARE(runs[0].status, store::RunStatus::Finished);
        QCOMPARE(runs[0].evaluations, 3);
        QCOMPARE(runs[0].searches, 1);
        QCOMPARE(runs[0].best, evaluation(kSpecs[1], 0).spec); // the filtered-out 0.05 is not best
        QCOMPARE(runs[0].wallSeconds, 4.5);

        const store::RunResult run = st.loadRun(id);
        QCOMPARE(run.command, std::string("search"));
        QCOMPARE(run.predicateNames, kNames);
        QCOMPARE(run.evaluations.size(), size_t(3));
        QCOMPARE(run.evaluations.front().spec, evaluation(kSpecs[1], 0).spec);
        QVERIFY(!run.evaluations.back().passedFilter);
        QVERIFY(run.answer.best);
        QCOMPARE(run.answer.best->wkl, 0.1);
        QCOMPARE(run.searches.size(), size_t(1));
        QCOMPARE(run.searches[0].steps.size(), size_t(1));
        QCOMPARE(run.searches[0].steps[0].candidates.size(), size_t(2));
        QVERIFY(run.searches[0].best == evaluation(kSpecs[1], 0).key);
        QCOMPARE(run.spaceClasses, base.spaceClasses);
        QVERIFY_THROWS_EXCEPTION(StoreError, st.loadRun(id + 10));
    }

    void aSearchStillRunningCanBeRead()
    {
        // `runs show` and the explorer read a run while its starts are still going: a trace
        // that has not stopped anywhere has no final node yet.
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        RunStore st(file.toStdString());
        const auto run = st.beginRun(baseRun(ex), ctx, "h");
        const auto e0 = evaluation(kSpecs[0], 0.5);
        st.addEvaluation(run.id, ctx, e0, kNames);
        search::SearchTrace t;
        t.startNode = e0.canonical;
        t.best = e0.key;
        search::StepRecord step;
        step.node = t.startNode;
        step.candidates = {e0.key};
        t.steps.push_back(step);
        const store::EvaluationLookup lookup = [&](const logic::CanonicalKey& k) {
            return k == e0.key ? &e0 : nullptr;
        };
        const auto j = store::traceJson(t, lookup, kNames, 1408, {});
        QVERIFY(!j.contains("final"));
        st.saveTrace(run.id, 0, 1, false, j.dump());
        const store::RunResult back = st.loadRun(run.id);
        QCOMPARE(back.searches.size(), size_t(1));
        QCOMPARE(back.searches[0].final.predicateCount(), 0);
        QCOMPARE(back.searches[0].steps.size(), size_t(1));
        // Older stores wrote an empty final node for a running start.
        auto old = j;
        old["final"] = "F() & G()";
        st.saveTrace(run.id, 0, 1, false, old.dump());
        QCOMPARE(st.loadRun(run.id).searches[0].final.predicateCount(), 0);
        // A finished trace keeps its final node.
        t.final = e0.canonical;
        st.saveTrace(run.id, 0, 1, true, store::traceJson(t, lookup, kNames, 1408, {}).dump());
        QVERIFY(st.loadRun(run.id).searches[0].final == e0.canonical);
    }

    void anUnfinishedRunIsTakenUpAgain()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        RunStore st(file.toStdString());
        const auto first = st.beginRun(baseRun(ex), ctx, "h");
        const auto again = st.beginRun(baseRun(ex), ctx, "h");
        QVERIFY(again.resumed);
        QCOMPARE(again.id, first.id);
        st.finishRun(first.id, store::RunStatus::Finished, 1.0);
        const auto fresh = st.beginRun(baseRun(ex), ctx, "h");
        QVERIFY(!fresh.resumed);
        QVERIFY(fresh.id != first.id);
        QVERIFY(st.beginRun(baseRun(ex), ctx, "other").id != fresh.id);
    }

    void theRecorderServesStoredEvaluationsAndStoresNewOnes()
    {
        QTemporaryDir dir;
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        auto st = std::make_shared<RunStore>(dir.filePath("s.db").toStdString());
        {
            store::RunRecorder rec(st, baseRun(ex), ctx, "r");
            search::EvaluationCache cache;
            rec.attach(cache);
            auto events = rec.wrap({}, cache);
            events.evaluationFinished(0, evaluation(kSpecs[0], 0.5), false);
            cache.insert(evaluation(kSpecs[0], 0.5));
            QCOMPARE(rec.computed(), 1);
        } // never finished: as if the process had died
        store::RunRecorder rec(st, baseRun(ex), ctx, "r");
        QVERIFY(rec.resumed());
        QCOMPARE(rec.storedAtStart(), 1);
        search::EvaluationCache cache;
        rec.attach(cache);
        QCOMPARE(cache.size(), 0); // nothing is listed before the run looks at it
        const auto hit = cache.find(evaluation(kSpecs[0], 0).key);
        QVERIFY(hit);
        QCOMPARE(hit->wkl, 0.5);
        QVERIFY(!cache.find(evaluation(kSpecs[1], 0).key));
        QCOMPARE(cache.size(), 1);
        rec.finish(cache, store::RunStatus::Finished, 2.0);
        QCOMPARE(st->runs().back().evaluations, 1);
    }

    void writersOnSeveralThreadsLoseNothing()
    {
        QTemporaryDir dir;
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        RunStore st(dir.filePath("s.db").toStdString());
        const auto run = st.beginRun(baseRun(ex), ctx, "h");
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        std::vector<std::thread> threads;
        for (int w = 0; w < 4; ++w)
            threads.emplace_back([&, w] {
                for (int k = w; k < 200; k += 4) {
                    auto e = evaluation(kSpecs[0], 0.0);
                    e.canonical = space.classes()[static_cast<size_t>(k)].canonical;
                    e.key = logic::canonicalKey(e.canonical);
                    e.spec = logic::toReference(e.canonical, kNames);
                    e.wkl = k;
                    st.addEvaluation(run.id, ctx, e, kNames);
                }
            });
        for (auto& t : threads)
            t.join();
        QCOMPARE(st.evaluations(ctx, kNames).size(), size_t(200));
        QCOMPARE(st.runs()[0].evaluations, 200);
    }

    void breakdownsRoundTrip()
    {
        QTemporaryDir dir;
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        RunStore st(dir.filePath("s.db").toStdString());
        const auto run = st.beginRun(baseRun(ex), ctx, "h");
        const auto e = evaluation(kSpecs[0], 0.5);
        st.addEvaluation(run.id, ctx, e, kNames);
        QVERIFY(!st.breakdown(ctx, e.key));
        search::StateBreakdown b;
        b.states = {3, 7};
        b.weight = {0.5, 1.0};
        b.kl = {0.1, 0.2};
        b.contribution = {0.05, 0.2};
        b.targetProbabilities = {{0.5, 0.5}, {1.0, 0.0}};
        b.candidateProbabilities = {{0.25, 0.75}, {0.9, 0.1}};
        st.saveBreakdown(ctx, e.key, b);
        const auto back = st.breakdown(ctx, e.key);
        QVERIFY(back);
        QCOMPARE(back->states, b.states);
        QCOMPARE(back->candidateProbabilities, b.candidateProbabilities);
    }

    // The explorer's on-demand work: kept outside any run, served to every later run, and its
    // breakdown kept with it.
    void anEvaluationKeptOutsideARunIsServedLater()
    {
        QTemporaryDir dir;
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        RunStore st(dir.filePath("s.db").toStdString());
        const auto run = st.beginRun(baseRun(ex), ctx, "h");
        st.addEvaluation(run.id, ctx, evaluation(kSpecs[0], 0.5), kNames);
        st.finishRun(run.id, store::RunStatus::Finished, 1.0);
        const auto kept = evaluation(kSpecs[1], 0.25);
        st.keepEvaluation(ctx, kept, kNames);
        st.keepEvaluation(ctx, kept, kNames); // again: one row
        const auto stored = st.evaluations(ctx, kNames);
        QCOMPARE(stored.size(), size_t(2));
        QCOMPARE(stored.at(kept.key).wkl, 0.25);
        QCOMPARE(stored.at(kept.key).residuals, kept.residuals);
        // No run lists it.
        QCOMPARE(st.runs().size(), size_t(1));
        QCOMPARE(st.runs()[0].evaluations, 1);
        QCOMPARE(st.loadRun(run.id).evaluations.size(), size_t(1));
        // Its breakdown is kept (a breakdown of a candidate the store does not hold is not).
        search::StateBreakdown b;
        b.states = {1};
        b.weight = {1.0};
        b.kl = {0.25};
        b.contribution = {0.25};
        b.targetProbabilities = {{1.0}};
        b.candidateProbabilities = {{1.0}};
        st.saveBreakdown(ctx, kept.key, b);
        QVERIFY(st.breakdown(ctx, kept.key));
        const auto unknown = evaluation(kSpecs[2], 0.1);
        st.saveBreakdown(ctx, unknown.key, b);
        QVERIFY(!st.breakdown(ctx, unknown.key));
    }

    void aFileThatIsNotADatabaseIsRefusedAndLeftAlone()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("notes.db");
        const std::string text(4096, 'x');
        writeBytes(file, text);
        const QString message = openError(file);
        QVERIFY2(message.contains(file) && message.contains("not a readable ltlens run store"),
                 qPrintable(message));
        QVERIFY(message.contains("left as it is"));
        QCOMPARE(fileBytes(file), text);
        QVERIFY(!QFile::exists(file + "-wal"));
    }

    void aTruncatedStoreIsRefusedAndLeftAlone()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        {
            const auto ex = experiment();
            const auto ctx = store::evaluationContext(ex);
            RunStore st(file.toStdString());
            const auto run = st.beginRun(baseRun(ex), ctx, "h");
            const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
            for (int k = 0; k < 300; ++k) {
                auto e = evaluation(kSpecs[0], k);
                e.canonical = space.classes()[static_cast<size_t>(k)].canonical;
                e.key = logic::canonicalKey(e.canonical);
                e.spec = logic::toReference(e.canonical, kNames);
                st.addEvaluation(run.id, ctx, e, kNames);
            }
        } // closing checkpoints the WAL into the file
        QVERIFY(!QFile::exists(file + "-wal"));
        const std::string whole = fileBytes(file);
        QVERIFY(whole.size() > 16 * 4096);
        const std::string half = whole.substr(0, whole.size() / 2);
        writeBytes(file, half);
        const QString message = openError(file);
        QVERIFY2(message.contains(file) &&
                     (message.contains("damaged") || message.contains("not a readable")),
                 qPrintable(message));
        QCOMPARE(fileBytes(file), half);
    }

    void aNewerSchemaIsRefusedAndLeftAlone()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        {
            RunStore st(file.toStdString());
        }
        rawSql(file, "PRAGMA user_version = 99");
        const std::string before = fileBytes(file);
        const QString message = openError(file);
        QVERIFY2(message.contains("newer ltlens") && message.contains("99"), qPrintable(message));
        QCOMPARE(fileBytes(file), before);
    }

    void anotherProgramsDatabaseIsRefused()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("other.db");
        rawSql(file, "CREATE TABLE photos(id INTEGER PRIMARY KEY, name TEXT); INSERT INTO "
                     "photos(name) VALUES('a')");
        const std::string before = fileBytes(file);
        const QString message = openError(file);
        QVERIFY2(message.contains("another program"), qPrintable(message));
        QCOMPARE(fileBytes(file), before);
    }

    void anOldEmptyStoreIsMigratedFromVersionZero()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("empty.db");
        writeBytes(file, ""); // an empty file is an SQLite database of version 0
        RunStore st(file.toStdString());
        QCOMPARE(st.schemaVersion(), RunStore::kSchemaVersion);
        QVERIFY(st.runs().empty());
    }

    void aFullDiskKeepsWhatWasStored()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        int stored = 0;
        QString message;
        {
            store::StoreOptions limited;
            limited.maxPageCount = 40; // 160 kB at 4 kB pages
            RunStore st(file.toStdString(), limited);
            const auto run = st.beginRun(baseRun(ex), ctx, "h");
            try {
                for (int k = 0; k < space.classCount(); ++k) {
                    auto e = evaluation(kSpecs[0], k);
                    e.canonical = space.classes()[static_cast<size_t>(k)].canonical;
                    e.key = logic::canonicalKey(e.canonical);
                    e.spec = logic::toReference(e.canonical, kNames);
                    st.addEvaluation(run.id, ctx, e, kNames);
                    ++stored;
                }
            } catch (const StoreError& e) {
                message = e.what();
            }
        }
        QVERIFY2(message.contains("disk is full") && message.contains("intact"),
                 qPrintable(message));
        QVERIFY(stored > 10);
        RunStore st(file.toStdString()); // quick_check passes
        const auto back = st.evaluations(ctx, kNames);
        QCOMPARE(int(back.size()), stored);
    }

    void aReadOnlyOpenNeedsAnExistingStore()
    {
        QTemporaryDir dir;
        store::StoreOptions ro;
        ro.readOnly = true;
        const QString missing = dir.filePath("missing.db");
        QVERIFY_THROWS_EXCEPTION(StoreError, RunStore(missing.toStdString(), ro));
        QVERIFY(!QFile::exists(missing));

        // An empty file is not a store to read (a writer would create the tables in it).
        const QString empty = dir.filePath("empty.db");
        writeBytes(empty, "");
        try {
            RunStore st(empty.toStdString(), ro);
            QFAIL("an empty file was read as a store");
        } catch (const StoreError& e) {
            QCOMPARE(QString(e.what()), empty + ": not an ltlens run store (it is empty)");
        }
        QCOMPARE(QFileInfo(empty).size(), qint64(0));
    }

    // Each damaged row is named by the file, the run and the row, in one line; the rows that
    // are not damaged still load.
    void damagedRowsAreNamed_data()
    {
        QTest::addColumn<QString>("sql");
        QTest::addColumn<QString>("expected");
        QTest::newRow("evaluation not JSON")
            << "UPDATE evaluations SET data = '{' WHERE id = 1"
            << "s.db: run 1: evaluation 1: damaged data (not JSON) | s.db: evaluation 1: damaged "
               "data (not JSON)";
        QTest::newRow("evaluation field missing")
            << "UPDATE evaluations SET data = json_remove(data, '$.wkl') WHERE id = 2"
            << "s.db: run 1: evaluation 2: data.wkl: missing | "
               "s.db: evaluation 2: data.wkl: missing";
        QTest::newRow("evaluation field of another type")
            << "UPDATE evaluations SET data = json_set(data, '$.wkl', 'low') WHERE id = 2"
            << "s.db: run 1: evaluation 2: data.wkl: wrong type | "
               "s.db: evaluation 2: data.wkl: wrong type";
        QTest::newRow("replicate figures that disagree")
            << "UPDATE evaluations SET data = json_set(data, '$.replicate_wkl', json('[0.1, "
               "0.2]'), "
               "'$.replicate_entropy', json('[0.3]'), '$.kept_replicate', 0) WHERE id = 2"
            << "s.db: run 1: evaluation 2: data: replicate_wkl, replicate_entropy and "
               "kept_replicate disagree";
        QTest::newRow("replicate figures incomplete")
            << "UPDATE evaluations SET data = json_set(data, '$.replicate_wkl', json('[0.1]')) "
               "WHERE id = 2"
            << "s.db: run 1: evaluation 2: data.replicate_entropy: missing";
        QTest::newRow("evaluation spec unparsable")
            << "UPDATE evaluations SET data = json_set(data, '$.spec', 'F(nope) & G(psi_ba_ra)') "
               "WHERE id = 2"
            << "s.db: run 1: evaluation 2: data.spec: column 3: unknown predicate 'nope'";
        QTest::newRow("trace not JSON") << "UPDATE search_traces SET data = '['"
                                        << "s.db: run 1: search 1: damaged data";
        QTest::newRow("trace field missing")
            << "UPDATE search_traces SET data = json_remove(data, '$.start_spec')"
            << "s.db: run 1: search 1: data.start_spec: missing";
        QTest::newRow("experiment") << "UPDATE experiments SET json = '{}'"
                                    << "s.db: run 1: the stored experiment is damaged";
        QTest::newRow("target spec") << "UPDATE targets SET spec = 'F(psi_x) & G(psi_ba_ra)'"
                                     << "s.db: run 1: target spec: column 3: unknown predicate";
        QTest::newRow("landscape") << "UPDATE runs SET landscape = '{'"
                                   << "s.db: run 1: the stored landscape is damaged";
        QTest::newRow("breakdown") << "UPDATE breakdowns SET data = '{\"states\": 3}'"
                                   << "s.db: a stored per-state breakdown is damaged";
        QTest::newRow("experiment field of another type")
            << "UPDATE experiments SET json = json_set(json, '$.evaluation', 'oops')"
            << "s.db: run 1: the stored experiment is damaged (evaluation: expected an object)";
        QTest::newRow("experiment not JSON")
            << "UPDATE experiments SET json = 'x'"
            << "s.db: run 1: the stored experiment is damaged (not JSON)";
        QTest::newRow("predicate name of another type")
            << "UPDATE experiments SET json = json_set(json, '$.predicates[1].name', 3)"
            << "s.db: run 1: the stored experiment is damaged (predicates[1].name: expected a "
               "string)";
        QTest::newRow("optional evaluation field of another type")
            << "UPDATE evaluations SET data = json_set(data, '$.entropy', 'high') WHERE id = 2"
            << "s.db: run 1: evaluation 2: damaged data ([json.exception.type_error.302]";
        QTest::newRow("trace count of another type")
            << "UPDATE search_traces SET data = json_set(data, '$.evaluated', 'many')"
            << "s.db: run 1: search 1: damaged data ([json.exception.type_error.302]";
        QTest::newRow("landscape field of another type")
            << "UPDATE runs SET landscape = '{\"vector_starts\": \"x\"}'"
            << "s.db: run 1: landscape.vector_starts: wrong type";
    }

    void damagedRowsAreNamed()
    {
        QFETCH(QString, sql);
        QFETCH(QString, expected);
        QTemporaryDir dir;
        QVERIFY(QDir::setCurrent(dir.path())); // so that messages name "s.db"
        const std::int64_t run = writeOneRun("s.db");
        QCOMPARE(run, std::int64_t(1));
        QCOMPARE(loadErrors("s.db", run), QString());
        rawSql("s.db", sql.toUtf8().constData());
        const QString errors = loadErrors("s.db", run);
        QDir::setCurrent(QDir::tempPath());
        QVERIFY2(errors.startsWith(expected), qPrintable(errors));
        QVERIFY(!errors.contains('\n'));
    }

    // A store another connection holds the write lock on: the message says so once the busy
    // timeout has passed, and the store is usable again when the lock goes.
    void aLockedStoreSaysSo()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        writeOneRun(file);
        sqlite3* holder = nullptr;
        QCOMPARE(sqlite3_open(file.toUtf8().constData(), &holder), SQLITE_OK);
        QCOMPARE(sqlite3_exec(holder, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
        store::StoreOptions impatient;
        impatient.busyTimeoutMs = 100;
        QString message;
        try {
            RunStore st(file.toStdString(), impatient);
            const auto ex = experiment();
            st.addEvaluation(1, store::evaluationContext(ex), evaluation(kSpecs[2], 0.2), kNames);
        } catch (const StoreError& e) {
            message = e.what();
        }
        sqlite3_exec(holder, "COMMIT", nullptr, nullptr, nullptr);
        sqlite3_close(holder);
        QVERIFY2(message.startsWith(file + ": locked by another process for too long while "),
                 qPrintable(message));
        QCOMPARE(loadErrors(file, 1), QString());
    }

    // A store in a folder that does not exist, and a store file that may not be written.
    void anUnwritableStoreSaysSo()
    {
        QTemporaryDir dir;
        const QString nowhere = dir.filePath("missing/s.db");
        const QString e1 = openError(nowhere);
        QVERIFY2(e1.startsWith(nowhere + ": cannot write ("), qPrintable(e1));

        const QString file = dir.filePath("s.db");
        writeOneRun(file);
        const std::string before = fileBytes(file);
        QVERIFY(
            QFile::setPermissions(file, QFile::ReadOwner | QFile::ReadGroup | QFile::ReadOther));
        QVERIFY(QFile::setPermissions(dir.path(), QFile::ReadOwner | QFile::ExeOwner |
                                                      QFile::ReadOther | QFile::ExeOther));
        // Root may write any file, so as root the open runs in a child as user "nobody".
        const QString e2 = asUnprivileged([&] { return openError(file); });
        QFile::setPermissions(dir.path(), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
        QVERIFY2(e2.startsWith(file + ": cannot write ("), qPrintable(e2));
        QVERIFY(fileBytes(file) == before);
    }

    // A store whose header says it is ours but whose version or tables are not is refused
    // before anything is written: the file stays byte for byte, and no WAL file appears.
    void aBadHeaderOrSchemaIsRefusedBeforeAnyWrite_data()
    {
        QTest::addColumn<QString>("sql");
        QTest::addColumn<QString>("expected");
        QTest::newRow("negative version") << "PRAGMA user_version = -1"
                                          << "s.db: an unknown store schema version -1; the file "
                                             "was left as it is";
        QTest::newRow("no version") << "PRAGMA user_version = 0"
                                    << "s.db: marked as an ltlens run store but without a schema "
                                       "version; the file was left as it is";
        QTest::newRow("a column missing")
            << "ALTER TABLE runs DROP COLUMN landscape"
            << "s.db: not the tables of an ltlens run store of schema 2 (table runs has no column "
               "landscape); the file was left as it is";
        QTest::newRow("a table missing")
            << "DROP TABLE claims"
            << "s.db: not the tables of an ltlens run store of schema 2 (no table claims); the "
               "file was left as it is";
        QTest::newRow("tables of version 1 marked as 2")
            << "DROP TABLE search_traces"
            << "s.db: not the tables of an ltlens run store of schema 2 (no table search_traces)";
    }

    void aBadHeaderOrSchemaIsRefusedBeforeAnyWrite()
    {
        QFETCH(QString, sql);
        QFETCH(QString, expected);
        QTemporaryDir dir;
        QVERIFY(QDir::setCurrent(dir.path())); // so that messages name "s.db"
        writeOneRun("s.db");
        rawSql("s.db", sql.toUtf8().constData());
        QVERIFY(!hasWalOrShm("s.db"));
        const std::string before = fileBytes("s.db");
        const QString message = openError("s.db");
        store::StoreOptions ro;
        ro.readOnly = true;
        QString readOnly;
        try {
            RunStore st("s.db", ro);
        } catch (const StoreError& e) {
            readOnly = e.what();
        }
        const bool left = fileBytes("s.db") == before && !hasWalOrShm("s.db");
        QDir::setCurrent(QDir::tempPath());
        QVERIFY2(message.startsWith(expected), qPrintable(message));
        QCOMPARE(readOnly, message);
        QVERIFY(left);
    }

    // A store of schema 1 (before claims) gains the claims table when a writer opens it.
    void aVersionOneStoreIsMigrated()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        writeOneRun(file);
        rawSql(file, "DROP TABLE claims; PRAGMA user_version = 1");
        {
            store::StoreOptions ro;
            ro.readOnly = true;
            const RunStore old(file.toStdString(), ro); // a reader leaves it at version 1
            QCOMPARE(old.schemaVersion(), 1);
            QCOMPARE(old.runs().size(), size_t(1));
        }
        RunStore st(file.toStdString());
        QCOMPARE(st.schemaVersion(), RunStore::kSchemaVersion);
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        QCOMPARE(st.loadRun(1).evaluations.size(), size_t(2));
        QVERIFY(st.claim(ctx, evaluation(kSpecs[2], 0.3).key, "a", 60) == RunStore::Claim::Claimed);
    }

    // Claims: a live one keeps others out, its owner may claim again, storing ends it, an
    // expired or released one is taken over, and renewing keeps it.
    void claimsAreSharedAndExpire()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        const auto ex = experiment();
        const auto ctx = store::evaluationContext(ex);
        RunStore a(file.toStdString());
        RunStore b(file.toStdString());
        const auto run = a.beginRun(baseRun(ex), ctx, "h");
        using Claim = RunStore::Claim;
        const auto e0 = evaluation(kSpecs[0], 0.5);
        QVERIFY(a.claim(ctx, e0.key, "A", 60) == Claim::Claimed);
        QVERIFY(b.claim(ctx, e0.key, "B", 60) == Claim::Busy);
        QVERIFY(a.claim(ctx, e0.key, "A", 60) == Claim::Claimed);
        QVERIFY(!b.evaluation(ctx, e0.key, kNames));
        a.addEvaluation(run.id, ctx, e0, kNames);
        QVERIFY(b.claim(ctx, e0.key, "B", 60) == Claim::Stored);
        const auto back = b.evaluation(ctx, e0.key, kNames);
        QVERIFY(back);
        QCOMPARE(back->wkl, 0.5);
        QCOMPARE(back->residuals, e0.residuals);

        // A lease of 0 s has run out at once: what a killed process leaves.
        const auto e1 = evaluation(kSpecs[1], 0.1);
        QVERIFY(a.claim(ctx, e1.key, "A", 0) == Claim::Claimed);
        QVERIFY(b.claim(ctx, e1.key, "B", 60) == Claim::Claimed);
        QVERIFY(a.claim(ctx, e1.key, "A", 60) == Claim::Busy);

        // Renewed, the same lease stays.
        const auto e2 = evaluation(kSpecs[2], 0.2);
        QVERIFY(a.claim(ctx, e2.key, "A", 0) == Claim::Claimed);
        a.renewClaims("A", 60);
        QVERIFY(b.claim(ctx, e2.key, "B", 60) == Claim::Busy);
        a.releaseClaim(ctx, e2.key, "A");
        QVERIFY(b.claim(ctx, e2.key, "B", 60) == Claim::Claimed);
        b.releaseClaims("B");
        QVERIFY(a.claim(ctx, e1.key, "A", 60) == Claim::Claimed);

        // A process of this host that is gone loses its claims at once, whatever its lease.
        const auto e3 = evaluation(kSpecs[3], 0.4);
        std::string gone = store::claimOwner("x");
        gone = "2147483646" + gone.substr(gone.find('@'));
        QVERIFY(a.claim(ctx, e3.key, gone, 3600) == Claim::Claimed);
        QVERIFY(b.claim(ctx, e3.key, "B", 60) == Claim::Claimed);

        // Another context's claim is another row.
        const auto other = store::evaluationContext(experiment(1.25));
        QVERIFY(b.claim(other, e1.key, "B", 60) == Claim::Claimed);
    }

    // A store in a folder and a file nobody may write (as root: read as user "nobody") is read
    // without a write, without a WAL or shared-memory file; as root it is read here too.
    void aReadOnlyStoreIsReadWithoutWriting()
    {
        QTemporaryDir dir;
        const QString folder = dir.filePath("ro");
        QVERIFY(QDir().mkpath(folder));
        const QString file = folder + "/s.db";
        writeOneRun(file);
        QVERIFY(!hasWalOrShm(file));
        const std::string before = fileBytes(file);
        QVERIFY(QFile::setPermissions(dir.path(), QFile::ReadOwner | QFile::WriteOwner |
                                                      QFile::ExeOwner | QFile::ExeOther));
        QVERIFY(
            QFile::setPermissions(file, QFile::ReadOwner | QFile::ReadGroup | QFile::ReadOther));
        QVERIFY(QFile::setPermissions(folder, QFile::ReadOwner | QFile::ExeOwner |
                                                  QFile::ReadOther | QFile::ExeOther));
        const QString unprivileged = asUnprivileged([&] { return readOnlyView(file); });
        const QString here = readOnlyView(file);
        const bool left = fileBytes(file) == before && !hasWalOrShm(file);
        QFile::setPermissions(folder, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
        QCOMPARE(unprivileged, QString("runs 1, run 1: 2 evaluations"));
        QCOMPARE(here, QString("runs 1, run 1: 2 evaluations"));
        QVERIFY(left);
    }

    // While a writer has the store open (its WAL file exists), a reader sees its commits.
    void aReadOnlyOpenSeesAWritersCommits()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("s.db");
        writeOneRun(file);
        RunStore writer(file.toStdString());
        const auto ex = experiment();
        writer.addEvaluation(1, store::evaluationContext(ex), evaluation(kSpecs[2], 0.2), kNames);
        QVERIFY(QFile::exists(file + "-wal"));
        QCOMPARE(readOnlyView(file), QString("runs 1, run 1: 3 evaluations"));
    }

    void aFileThatCannotBeReadIsNamedWhenHashed()
    {
        QTemporaryDir dir;
        try {
            sha256OfFile(dir.path().toStdString());
            QFAIL("a folder was hashed");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()), dir.path() + ": read error");
        }
        const QString missing = dir.filePath("none.pt");
        QVERIFY_THROWS_EXCEPTION(InputError, sha256OfFile(missing.toStdString()));
    }
};

QTEST_GUILESS_MAIN(TstRunStore)
#include "tst_run_store.moc"
