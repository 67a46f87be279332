// The run store through ltlens-cli: killed, interrupted and concurrent runs, bad store files.
#include "store/run_store.h"
#include "support/comparable_results.h"
#include "support/json_file.h"
#include "support/run_cli.h"
#include "support/test_timing.h"

#include <csignal>
#include <map>
#include <nlohmann/json.hpp>

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include <sqlite3.h>

using ltlens::testing::runCli;
using nlohmann::json;

namespace {

const QString kExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";

QStringList searchArgs(const QString& out, const QStringList& extra = {},
                       const QString& threads = "2")
{
    return QStringList{"search", kExperiment, "--starts", "2", "--threads", threads, "--out", out} +
           extra;
}

// runCli stretches this in sanitizer builds (support/test_timing.h); the waits below too.
const int kRunTimeoutMs = 120000;

ltlens::testing::CliResult run(const QStringList& args)
{
    return runCli(args, kRunTimeoutMs);
}

using ltlens::testing::readJson;

// results.json without the times (support/comparable_results.h), and without the experiment's
// file: a run store keeps the experiment, not the file it was read from.
json comparable(json j)
{
    j = ltlens::testing::withoutTimes(std::move(j));
    j.erase("experiment_file");
    return j;
}

// Starts a search and waits until it has computed `atLeast` evaluations (one stderr line each
// when stderr is not a terminal).
bool startAndWait(QProcess& p, const QStringList& args, int atLeast)
{
    p.start(LTLENS_CLI_PATH, args);
    if (!p.waitForStarted())
        return false;
    QByteArray err;
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < ltlens::testing::scaledMs(kRunTimeoutMs)) {
        p.waitForReadyRead(100);
        err += p.readAllStandardError();
        if (err.count("evaluated ") >= atLeast)
            return true;
        if (p.state() == QProcess::NotRunning)
            return false;
    }
    return false;
}

int storedEvaluations(const QString& store)
{
    ltlens::store::StoreOptions ro;
    ro.readOnly = true;
    const ltlens::store::RunStore st(store.toStdString(), ro);
    int n = 0;
    for (const auto& r : st.runs())
        n += r.evaluations;
    return n;
}

std::pair<int, int> computedAndReused(const QString& out)
{
    const auto m = QRegularExpression("computed: (\\d+), from the store: (\\d+)").match(out);
    if (!m.hasMatch())
        return {-1, -1};
    return {m.captured(1).toInt(), m.captured(2).toInt()};
}

QByteArray fileBytes(const QString& path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

// The capture-the-flag experiment cut to three predicates and a spec target: 96 classes, an
// exhaustive run of a few seconds.
QStringList smallExhaustiveArgs(const QString& out)
{
    return {"exhaustive",
            kExperiment,
            "--threads",
            "2",
            "--out",
            out,
            "--set",
            "predicates=[{\"name\":\"psi_ba_ra\",\"feature\":\"d_ba_ra\",\"threshold\":1.5},"
            "{\"name\":\"psi_ba_rf\",\"feature\":\"d_ba_rf\",\"threshold\":1.0},"
            "{\"name\":\"psi_ba_bt\",\"feature\":\"d_ba_bt\",\"threshold\":1.0}]",
            "target={\"spec\":\"F(psi_ba_rf) & G(!psi_ba_ra)\"}"};
}

} // namespace

class TstStoreFaults : public QObject {
    Q_OBJECT
private slots:
    void initTestCase()
    {
        QVERIFY(m_dir.isValid());
        const auto r = run(searchArgs(m_dir.filePath("ref"), {"--quiet"}));
        QVERIFY2(r.code == 0, qPrintable(r.err));
        m_reference = comparable(readJson(m_dir.filePath("ref/results.json")));
        QVERIFY(m_reference.contains("evaluations"));
        m_total = static_cast<int>(m_reference["evaluations"].size());
        QVERIFY(m_total > 60);
        QCOMPARE(computedAndReused(r.out), std::make_pair(m_total, 0));
    }

    void aKilledSearchFinishesWithTheUninterruptedResults()
    {
        const QString out = m_dir.filePath("killed");
        {
            QProcess p;
            QVERIFY(startAndWait(p, searchArgs(out), 40));
            p.kill(); // SIGKILL: no chance to clean up
            QVERIFY(p.waitForFinished());
        }
        QVERIFY(!QFile::exists(out + "/results.json"));
        const int stored = storedEvaluations(out + "/store.db");
        QVERIFY2(stored >= 40 && stored < m_total, qPrintable(QString::number(stored)));

        const auto r = run(searchArgs(out, {"--quiet"}));
        QVERIFY2(r.code == 0, qPrintable(r.err));
        // Only what was not stored is evaluated again.
        QCOMPARE(computedAndReused(r.out), std::make_pair(m_total - stored, stored));
        QCOMPARE(comparable(readJson(out + "/results.json")), m_reference);
        ltlens::store::StoreOptions ro;
        ro.readOnly = true;
        const ltlens::store::RunStore st((out + "/store.db").toStdString(), ro);
        QCOMPARE(st.runs().size(), size_t(1));
        QCOMPARE(st.runs()[0].status, ltlens::store::RunStatus::Finished);
    }

    void sigintAndSigtermStopWithinTwoSeconds_data()
    {
        QTest::addColumn<int>("sig");
        QTest::newRow("SIGINT") << int(SIGINT);
        QTest::newRow("SIGTERM") << int(SIGTERM);
    }

    void sigintAndSigtermStopWithinTwoSeconds()
    {
        QFETCH(int, sig);
        const QString out = m_dir.filePath(QString("signal-%1").arg(sig));
        QProcess p;
        QVERIFY(startAndWait(p, searchArgs(out), 30));
        QElapsedTimer t;
        t.start();
        QCOMPARE(::kill(static_cast<pid_t>(p.processId()), sig), 0);
        QVERIFY(p.waitForFinished(ltlens::testing::scaledMs(10000)));
        const qint64 ms = t.elapsed();
        QVERIFY2(ms < ltlens::testing::scaledMs(2000),
                 qPrintable(QString("stopped after %1 ms").arg(ms)));
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        QCOMPARE(p.exitCode(), 128 + sig);
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(err.contains("stopped after") && err.contains("the same command continues"),
                 qPrintable(err));
        ltlens::store::StoreOptions ro;
        ro.readOnly = true;
        {
            const ltlens::store::RunStore st((out + "/store.db").toStdString(),
                                             ro); // passes quick_check
            QCOMPARE(st.runs().at(0).status, ltlens::store::RunStatus::Stopped);
        }
        const auto r = run(searchArgs(out, {"--quiet"}));
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(comparable(readJson(out + "/results.json")), m_reference);
    }

    // Commands other than the searches stop on SIGINT too: PPO training checks the stop between
    // rollouts, and nothing is written.
    void trainTargetStopsOnSigint()
    {
        const QString policy = m_dir.filePath("stopped.pt");
        QProcess p;
        p.start(LTLENS_CLI_PATH, {"train-target", kExperiment, "--learner", "ppo", "--spec",
                                  "F(psi_ba_rf) & G(!psi_ba_ra)", "--set",
                                  "learner.ppo.steps=100000000", "--out", policy});
        QVERIFY(p.waitForStarted());
        QByteArray out;
        QElapsedTimer wait;
        wait.start();
        while (!out.contains("step ") && p.state() == QProcess::Running &&
               wait.elapsed() < ltlens::testing::scaledMs(kRunTimeoutMs)) {
            p.waitForReadyRead(100);
            out += p.readAllStandardOutput();
        }
        QVERIFY2(out.contains("step "), p.readAllStandardError().constData());
        QElapsedTimer t;
        t.start();
        QCOMPARE(::kill(static_cast<pid_t>(p.processId()), SIGINT), 0);
        QVERIFY(p.waitForFinished(ltlens::testing::scaledMs(10000)));
        const qint64 ms = t.elapsed();
        QVERIFY2(ms < ltlens::testing::scaledMs(2000),
                 qPrintable(QString("stopped after %1 ms").arg(ms)));
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        QCOMPARE(p.exitCode(), 130);
        const QString err = QString::fromUtf8(p.readAllStandardError()).trimmed();
        QCOMPARE(err.split('\n').last(), QString("ltlens-cli: stopped"));
        QVERIFY(!QFile::exists(policy));
    }

    void twoProcessesShareOneStore()
    {
        const QString store = m_dir.filePath("shared.db");
        QProcess a, b;
        a.start(LTLENS_CLI_PATH,
                searchArgs(m_dir.filePath("a"), {"--store", store, "--quiet"}, "1"));
        b.start(LTLENS_CLI_PATH,
                searchArgs(m_dir.filePath("b"), {"--store", store, "--quiet"}, "1"));
        QVERIFY(a.waitForFinished(ltlens::testing::scaledMs(kRunTimeoutMs)) &&
                b.waitForFinished(ltlens::testing::scaledMs(kRunTimeoutMs)));
        QVERIFY2(a.exitCode() == 0, a.readAllStandardError().constData());
        QVERIFY2(b.exitCode() == 0, b.readAllStandardError().constData());
        QCOMPARE(comparable(readJson(m_dir.filePath("a/results.json"))), m_reference);
        QCOMPARE(comparable(readJson(m_dir.filePath("b/results.json"))), m_reference);
        ltlens::store::StoreOptions ro;
        ro.readOnly = true;
        const ltlens::store::RunStore st(store.toStdString(), ro);
        const auto runs = st.runs();
        QCOMPARE(runs.size(), size_t(2)); // the live run of one is not taken over by the other
        for (const auto& r : runs) {
            QCOMPARE(r.status, ltlens::store::RunStatus::Finished);
            QCOMPARE(r.evaluations, m_total);
        }
        // Each candidate is stored once, whichever process computed it first.
        const auto ex = ltlens::loadExperiment(kExperiment.toStdString());
        QCOMPARE(
            int(st.evaluations(ltlens::store::evaluationContext(ex), ex.predicates.names()).size()),
            m_total);
    }

    void aChangedInputDoesNotReuseStoredResults()
    {
        const QString out = m_dir.filePath("ref");
        const auto r = run({"search", kExperiment, "--starts", "1", "--threads", "2", "--out", out,
                            "--quiet", "--set", "learner.temperature=0.004"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const auto [computed, reused] = computedAndReused(r.out);
        QVERIFY(computed > 0);
        QCOMPARE(reused, 0);
        // The unchanged inputs are served entirely from the store.
        const auto again = run(searchArgs(out, {"--quiet"}));
        QCOMPARE(computedAndReused(again.out), std::make_pair(0, m_total));
    }

    void runsListsShowsAndExportsWithoutRecomputing()
    {
        const QString store = m_dir.filePath("ref/store.db");
        const auto list = run({"runs", store});
        QVERIFY2(list.code == 0, qPrintable(list.err));
        QVERIFY(list.out.contains("finished") && list.out.contains("ctf-paper"));
        const auto show = run({"runs", store, "show", "1", "--top", "3"});
        QVERIFY2(show.code == 0, qPrintable(show.err));
        QVERIFY(show.out.contains("search 2:") && show.out.contains("top 3:"));
        const QString out = m_dir.filePath("exported");
        const auto ex = run({"runs", store, "export", "1", "--out", out});
        QVERIFY2(ex.code == 0, qPrintable(ex.err));
        for (const char* f :
             {"results.json", "evaluations.csv", "searches.csv", "table.md", "table.tex"})
            QVERIFY(QFile::exists(out + "/" + f));
        json exported = readJson(out + "/results.json");
        // The export of run 1 is the first run's file exactly (same stored seconds too).
        exported.erase("timing");
        QCOMPARE(comparable(exported), m_reference);
        const auto missing = run({"runs", store, "show", "99"});
        QCOMPARE(missing.code, 2);
        QVERIFY(missing.err.contains("no run 99"));
        const auto none = run({"runs", m_dir.filePath("none.db")});
        QCOMPARE(none.code, 2);
        QVERIFY(!QFile::exists(m_dir.filePath("none.db")));
    }

    // A write the operating system refuses (a file-size limit in the child stands in for a full
    // disk): exit 2 with one line naming the file, the previous result files byte for byte, no
    // temporary file, and the run not marked finished, so the same command finishes it later.
    void aFailedResultsWriteKeepsThePreviousFilesAndTheRunOpen()
    {
        const QString out = m_dir.filePath("limited");
        const QStringList args = smallExhaustiveArgs(out) + QStringList{"--quiet"};
        const auto first = run(args);
        QVERIFY2(first.code == 0, qPrintable(first.err));
        const QStringList names{"results.json", "evaluations.csv", "searches.csv", "table.md",
                                "table.tex"};
        std::map<QString, QByteArray> before;
        for (const auto& n : names)
            before[n] = fileBytes(out + "/" + n);
        const qint64 size = before["results.json"].size();
        QVERIFY(size > 40000);

        // Served from the store, the second run writes little to it; results.json does not fit.
        QProcess p;
        p.start("/bin/sh", QStringList{"-c", "trap '' XFSZ; exec prlimit --fsize=$0 -- \"$@\"",
                                       QString::number(size - 10000), LTLENS_CLI_PATH} +
                               args);
        QVERIFY(p.waitForFinished(ltlens::testing::scaledMs(kRunTimeoutMs)));
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QCOMPARE(p.exitCode(), 2);
        QCOMPARE(err, "ltlens-cli: " + out + "/results.json: cannot write (File too large)\n");
        for (const auto& n : names)
            QVERIFY2(fileBytes(out + "/" + n) == before[n], qPrintable(n));
        QCOMPARE(QDir(out).entryList(QDir::Files | QDir::Hidden),
                 QStringList({"evaluations.csv", "results.json", "searches.csv", "store.db",
                              "table.md", "table.tex"}));
        {
            ltlens::store::StoreOptions ro;
            ro.readOnly = true;
            const ltlens::store::RunStore st((out + "/store.db").toStdString(), ro);
            const auto runs = st.runs();
            QCOMPARE(runs.size(), size_t(2));
            QCOMPARE(runs[0].status, ltlens::store::RunStatus::Finished);
            QCOMPARE(runs[1].status, ltlens::store::RunStatus::Failed);
        }
        // With room again the same command takes the run up and writes the files.
        const auto again = run(args);
        QVERIFY2(again.code == 0, qPrintable(again.err));
        QCOMPARE(computedAndReused(again.out).first, 0);
        QCOMPARE(comparable(readJson(out + "/results.json")),
                 comparable(json::parse(before["results.json"].toStdString())));
    }

    // A store in a folder and file nobody may write is listed, shown and exported without any
    // change to it (as root, where permissions do not stop writes, the file is compared byte for
    // byte and no WAL or shared-memory file may appear).
    void aReadOnlyStoreIsListedShownAndExported()
    {
        const QString folder = m_dir.filePath("readonly");
        QVERIFY(QDir().mkpath(folder));
        const QString store = folder + "/store.db";
        QVERIFY(QFile::copy(m_dir.filePath("ref/store.db"), store));
        QVERIFY(!QFile::exists(m_dir.filePath("ref/store.db-wal")));
        const QByteArray before = fileBytes(store);
        QVERIFY(QFile::setPermissions(store, QFile::ReadOwner | QFile::ReadOther));
        QVERIFY(QFile::setPermissions(folder, QFile::ReadOwner | QFile::ExeOwner |
                                                  QFile::ReadOther | QFile::ExeOther));
        const QString exported = m_dir.filePath("from-readonly");
        const auto list = run({"runs", store});
        const auto show = run({"runs", store, "show", "1"});
        const auto ex = run({"runs", store, "export", "1", "--out", exported});
        const bool unchanged = fileBytes(store) == before && !QFile::exists(store + "-wal") &&
                               !QFile::exists(store + "-shm");
        QFile::setPermissions(folder, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
        QVERIFY2(list.code == 0 && list.out.contains("finished"), qPrintable(list.err));
        QVERIFY2(show.code == 0 && show.out.contains("search 2:"), qPrintable(show.err));
        QVERIFY2(ex.code == 0, qPrintable(ex.err));
        QVERIFY(unchanged);
        json j = readJson(exported + "/results.json");
        j.erase("timing");
        QCOMPARE(comparable(j), m_reference);
    }

    // A stored experiment with a field of the wrong type: one line naming the store and the run,
    // exit 2, for show and export alike.
    void aDamagedStoredExperimentExitsTwoWithOneLine()
    {
        const QString store = m_dir.filePath("damaged.db");
        QVERIFY(QFile::copy(m_dir.filePath("ref/store.db"), store));
        QVERIFY(QFile::setPermissions(store, QFile::ReadOwner | QFile::WriteOwner));
        sqlite3* db = nullptr;
        QCOMPARE(sqlite3_open(store.toUtf8().constData(), &db), SQLITE_OK);
        const int rc =
            sqlite3_exec(db, "UPDATE experiments SET json = json_set(json, '$.evaluation', 'oops')",
                         nullptr, nullptr, nullptr);
        sqlite3_close(db);
        QCOMPARE(rc, SQLITE_OK);
        for (const QStringList& args :
             {QStringList{"runs", store, "show", "1"},
              QStringList{"runs", store, "export", "1", "--out", m_dir.filePath("damaged")}}) {
            const auto r = run(args);
            QCOMPARE(r.code, 2);
            QCOMPARE(r.err, "ltlens-cli: " + store +
                                ": run 1: the stored experiment is damaged (evaluation: expected "
                                "an object)\n");
        }
    }

    // Two exhaustive runs on one store share the work through claims: together they compute
    // each candidate about once (the second starts while the first is under way), and both
    // give the same answer.
    void twoExhaustiveRunsComputeEachCandidateOnce()
    {
        const QString store = m_dir.filePath("claims.db");
        auto args = [&](const QString& out) {
            return QStringList{"exhaustive", kExperiment, "--set",   "search.clauses=false",
                               "--threads",  "1",         "--store", store,
                               "--out",      out};
        };
        QProcess a, b;
        QVERIFY(startAndWait(a, args(m_dir.filePath("x1")), 20));
        b.start(LTLENS_CLI_PATH, args(m_dir.filePath("x2")));
        QVERIFY(a.waitForFinished(ltlens::testing::scaledMs(4 * kRunTimeoutMs)) &&
                b.waitForFinished(ltlens::testing::scaledMs(4 * kRunTimeoutMs)));
        const QString outA = QString::fromUtf8(a.readAllStandardOutput());
        const QString outB = QString::fromUtf8(b.readAllStandardOutput());
        QVERIFY2(a.exitCode() == 0, a.readAllStandardError().constData());
        QVERIFY2(b.exitCode() == 0, b.readAllStandardError().constData());
        const int classes = 640;
        const auto [computedA, reusedA] = computedAndReused(outA);
        const auto [computedB, reusedB] = computedAndReused(outB);
        QCOMPARE(computedA + reusedA, classes);
        QCOMPARE(computedB + reusedB, classes);
        QVERIFY2(computedA + computedB <= classes * 6 / 5,
                 qPrintable(QString("computed %1 + %2").arg(computedA).arg(computedB)));
        QVERIFY2(computedB > 0 && computedA > 0, qPrintable(outA + outB));
        const json ja = readJson(m_dir.filePath("x1/results.json"));
        const json jb = readJson(m_dir.filePath("x2/results.json"));
        QCOMPARE(ja["best"]["canonical"], jb["best"]["canonical"]);
        QCOMPARE(comparable(ja)["evaluations"], comparable(jb)["evaluations"]);
    }

    void aBadStoreFileStopsTheCommandAndIsLeftAlone()
    {
        const QString store = m_dir.filePath("garbage.db");
        QFile f(store);
        QVERIFY(f.open(QIODevice::WriteOnly));
        const QByteArray bytes(8192, 'z');
        f.write(bytes);
        f.close();
        const QString out = m_dir.filePath("bad");
        const auto r = run(searchArgs(out, {"--store", store, "--quiet"}));
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(store) && r.err.contains("left as it is"), qPrintable(r.err));
        QCOMPARE(r.err.count('\n'), 1);
        QVERIFY(!QFile::exists(out + "/results.json"));
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), bytes);
    }

private:
    QTemporaryDir m_dir;
    json m_reference;
    int m_total = 0;
};

QTEST_GUILESS_MAIN(TstStoreFaults)
#include "tst_store_faults.moc"
