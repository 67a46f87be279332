// ltlens-cli as a job of several ranks under OpenMPI's mpirun (oversubscribed on this machine):
// the same results as one process, a killed worker resumed from rank 0's store, and bad input on
// any rank ending the whole job with one line.
#include "support/comparable_results.h"
#include "support/json_file.h"
#include "support/small_rl_budget.h"
#include "support/stored_evaluations.h"
#include "support/test_timing.h"

#include <csignal>
#include <nlohmann/json.hpp>

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include <unistd.h>

using ltlens::testing::readJson;
using ltlens::testing::storedEvaluations;
using ltlens::testing::withoutTimes;
using nlohmann::json;

namespace {

const QString kCtf = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";
const QString kParking = LTLENS_SOURCE_DIR "/resources/experiments/parking_paper.json";
const QString kParkingTarget = LTLENS_SOURCE_DIR "/resources/policies/parking_target.pt";
const int kTimeoutMs = 300000;

struct Result {
    int code = 0; // -1: timeout
    QString out;
    QString err;
};

// mpirun's own arguments for `ranks` ranks on this 2-core machine (as root, the flag it asks for).
QStringList mpirunArgs(int ranks)
{
    QStringList a{"--oversubscribe", "-np", QString::number(ranks)};
    if (::geteuid() == 0)
        a.prepend("--allow-run-as-root");
    return a;
}

// `launch`: mpirun's arguments up to the program (several for a job of several programs).
Result mpirun(const QStringList& launch, int timeoutMs = kTimeoutMs)
{
    QProcess p;
    p.start(LTLENS_MPIEXEC, launch);
    if (!p.waitForFinished(ltlens::testing::scaledMs(timeoutMs))) {
        p.kill();
        p.waitForFinished();
        return {-1, {}, "timeout"};
    }
    return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()),
            QString::fromUtf8(p.readAllStandardError())};
}

Result ranks(int count, const QStringList& cli, int timeoutMs = kTimeoutMs)
{
    return mpirun(mpirunArgs(count) + QStringList{LTLENS_CLI_PATH} + cli, timeoutMs);
}

// Lines ltlens-cli wrote (mpirun adds its own banner about the job's end).
QStringList ourLines(const QString& err)
{
    QStringList out;
    for (const auto& line : err.split('\n'))
        if (line.startsWith("ltlens-cli:"))
            out << line;
    return out;
}

// The pid of rank `rank` of the job whose command line holds `marker`, or 0.
pid_t rankPid(int rank, const QString& marker)
{
    for (const auto& name : QDir("/proc").entryList(QDir::Dirs)) {
        bool number = false;
        const pid_t pid = name.toInt(&number);
        if (!number)
            continue;
        QFile cmdline("/proc/" + name + "/cmdline");
        QFile environ("/proc/" + name + "/environ");
        if (!cmdline.open(QIODevice::ReadOnly) || !environ.open(QIODevice::ReadOnly))
            continue;
        const QByteArray args = cmdline.readAll();
        if (!args.startsWith(QByteArray(LTLENS_CLI_PATH)) || !args.contains(marker.toUtf8()))
            continue;
        if (environ.readAll().split('\0').contains("OMPI_COMM_WORLD_RANK=" +
                                                   QByteArray::number(rank)))
            return pid;
    }
    return 0;
}

} // namespace

class TstMpi : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QVERIFY(m_dir.isValid()); }

    void threeRanksSearchAsOneProcessDoes()
    {
        const QStringList args{"search", kCtf, "--starts", "3", "--no-store", "--quiet"};
        const auto one =
            ranks(1, args + QStringList{"--threads", "2", "--out", m_dir.filePath("s1")});
        QVERIFY2(one.code == 0, qPrintable(one.err));
        QVERIFY2(one.out.contains("s on 2 threads"), qPrintable(one.out));
        const auto three =
            ranks(3, args + QStringList{"--threads", "1", "--out", m_dir.filePath("s3")});
        QVERIFY2(three.code == 0, qPrintable(three.err));
        QVERIFY2(three.out.contains("s on 2 worker threads on 2 ranks"), qPrintable(three.out));
        QVERIFY2(three.out.contains(QRegularExpression(
                     "between ranks: [0-9]+ candidates, [0-9.]+ ms each \\(round trip less the "
                     "evaluation\\); [0-9]+ exact twins copied on rank 0")),
                 qPrintable(three.out));
        const auto a = withoutTimes(readJson(m_dir.filePath("s1/results.json")));
        const auto b = withoutTimes(readJson(m_dir.filePath("s3/results.json")));
        QVERIFY(a.contains("evaluations") && a["searches"].size() == 3);
        QVERIFY2(a == b, qPrintable(QString::fromStdString(json::diff(a, b).dump())));
        // The answer lines are the same too.
        QCOMPARE(one.out.section("\nwall:", 0, 0), three.out.section("\nwall:", 0, 0));
    }

    void threeRanksTrainAsOneProcessDoes()
    {
        QStringList args{"search",     kParking,
                         "--policy",   kParkingTarget,
                         "--starts",   "2",
                         "--no-store", "--quiet",
                         "--set",      "search.max_steps=1",
                         "--set",      "search.extension_steps=0",
                         "--set",      "search.expansion=false"};
        args += ltlens::testing::setArguments(ltlens::testing::kSmallRlBudget);
        const auto one =
            ranks(1, args + QStringList{"--threads", "2", "--out", m_dir.filePath("r1")});
        QVERIFY2(one.code == 0, qPrintable(one.err));
        const auto three =
            ranks(3, args + QStringList{"--threads", "1", "--out", m_dir.filePath("r3")});
        QVERIFY2(three.code == 0, qPrintable(three.err));
        const auto a = withoutTimes(readJson(m_dir.filePath("r1/results.json")));
        const auto b = withoutTimes(readJson(m_dir.filePath("r3/results.json")));
        QVERIFY(a["evaluations"].size() > 3);
        QCOMPARE(a["evaluations"][0]["learner"].get<std::string>(), std::string("ppo"));
        QVERIFY2(a == b, qPrintable(QString::fromStdString(json::diff(a, b).dump())));
    }

    void aKilledWorkerLosesNothing()
    {
        const QString store = m_dir.filePath("kill.db");
        // The paper's 1,408 classes: long enough to kill a worker in the middle.
        const QStringList args{"exhaustive", kCtf,  "--threads", "1",
                               "--store",    store, "--out",     m_dir.filePath("kill")};
        QProcess job;
        job.start(LTLENS_MPIEXEC, mpirunArgs(3) + QStringList{LTLENS_CLI_PATH} + args);
        QVERIFY(job.waitForStarted());
        QByteArray err;
        QElapsedTimer t;
        t.start();
        while (err.count("evaluated ") < 100 && job.state() == QProcess::Running &&
               t.elapsed() < ltlens::testing::scaledMs(kTimeoutMs)) {
            job.waitForReadyRead(100);
            err += job.readAllStandardError();
        }
        QVERIFY2(err.count("evaluated ") >= 100, err.constData());
        const pid_t worker = rankPid(1, m_dir.filePath("kill"));
        QVERIFY(worker > 0);
        QCOMPARE(::kill(worker, SIGKILL), 0);
        QVERIFY(job.waitForFinished(ltlens::testing::scaledMs(kTimeoutMs)));
        QVERIFY(job.exitCode() != 0);
        err += job.readAllStandardError();
        // Rank 0 says what it kept and what the dead rank was evaluating.
        QVERIFY2(
            QString(err).contains(QRegularExpression(
                "ltlens-cli: stopped after [0-9.]+ s; [0-9]+ new evaluations are in .*kill.db; "
                "the same command continues the run \\(unanswered: (.*; )?rank 1: F\\(")),
            err.constData());
        const int kept = storedEvaluations(store);
        QVERIFY2(kept >= 100 && kept < 1408, qPrintable(QString::number(kept)));

        const auto resumed = ranks(3, args);
        QVERIFY2(resumed.code == 0, qPrintable(resumed.err));
        const auto m =
            QRegularExpression("computed: (\\d+), from the store: (\\d+)").match(resumed.out);
        QVERIFY2(m.hasMatch(), qPrintable(resumed.out));
        QCOMPARE(m.captured(2).toInt(), kept);
        QCOMPARE(m.captured(1).toInt() + kept, 1408);

        const auto reference = ranks(1, QStringList{"exhaustive", kCtf, "--threads", "2",
                                                    "--no-store", "--out", m_dir.filePath("ref")});
        QVERIFY2(reference.code == 0, qPrintable(reference.err));
        auto a = withoutTimes(readJson(m_dir.filePath("ref/results.json")));
        auto b = withoutTimes(readJson(m_dir.filePath("kill/results.json")));
        // A resumed run says so, and a stored run keeps its experiment, not its file.
        for (auto* j : {&a, &b})
            for (const char* k : {"experiment_file", "threads"})
                j->erase(k);
        QVERIFY2(a["evaluations"] == b["evaluations"],
                 qPrintable(QString::fromStdString(json::diff(a, b).dump().substr(0, 2000))));
        QCOMPARE(a["best"], b["best"]);
    }

    void badInputOnAnyRankEndsTheJobWithOneLine()
    {
        const QStringList search{"search", kCtf,    "--no-store",         "--threads",
                                 "1",      "--out", m_dir.filePath("bad")};
        // On every rank alike: rank 0 says it once.
        auto r = ranks(3, search + QStringList{"--set", "search.starts=0"});
        QCOMPARE(r.code, 2);
        QCOMPARE(ourLines(r.err).size(), 1);
        QVERIFY2(ourLines(r.err).front().contains("search.starts"), qPrintable(r.err));

        r = ranks(3, search + QStringList{"--set", "learner.warm_start=true"});
        QCOMPARE(r.code, 2);
        QCOMPARE(ourLines(r.err),
                 QStringList{"ltlens-cli: " + kCtf +
                             ": learner.warm_start: solver states do not travel between MPI "
                             "ranks; leave it off in a job of several ranks"});

        // On the workers alone: no folder for rank 0's files.
        r = mpirun(mpirunArgs(1) + QStringList{LTLENS_CLI_PATH} + search + QStringList{":"} +
                   mpirunArgs(2).mid(mpirunArgs(2).indexOf("-np")) +
                   QStringList{"env", "TMPDIR=/nonexistent/folder", LTLENS_CLI_PATH} + search);
        QCOMPARE(r.code, 2);
        QCOMPARE(ourLines(r.err).size(), 1);
        QVERIFY2(ourLines(r.err).front().contains(
                     QRegularExpression("^ltlens-cli: rank [12]: TMPDIR: no folder for the files "
                                        "rank 0 sent")),
                 qPrintable(r.err));

        // Another build of the program on a worker.
        const QString other = m_dir.filePath("other-ltlens-cli");
        QVERIFY(QFile::copy(LTLENS_CLI_PATH, other));
        {
            QFile f(other);
            QVERIFY(f.open(QIODevice::Append));
            f.write("another build");
        }
        QFile::setPermissions(other, QFile::permissions(LTLENS_CLI_PATH));
        r = mpirun(mpirunArgs(2) + QStringList{LTLENS_CLI_PATH} + search + QStringList{":"} +
                   QStringList{"-np", "1", other} + search);
        QCOMPARE(r.code, 2);
        QCOMPARE(ourLines(r.err).size(), 1);
        QVERIFY2(ourLines(r.err).front().startsWith(
                     "ltlens-cli: rank 2: its program differs from rank 0's"),
                 qPrintable(r.err));
    }

    void otherCommandsRunOnRankZero()
    {
        const auto r = ranks(3, {"space", kCtf});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QCOMPARE(r.out.count("classes"), ranks(1, {"space", kCtf}).out.count("classes"));
        QVERIFY(r.out.count("classes") >= 1);
    }

private:
    QTemporaryDir m_dir;
};

QTEST_GUILESS_MAIN(TstMpi)
#include "tst_mpi.moc"
