// A Gymnasium user's path without Gymnasium: FrozenLake 4x4 exported from its toy-text table
// with tools/export_finite_mdp.py, a Q-table policy converted by tools/export_tabular_policy.py,
// both read by ltlens and explained.
#include "support/run_cli.h"

#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>

namespace {

// Debian's interpreter: a python3 earlier on PATH may not have Debian's NumPy.
const char* const kPython = "/usr/bin/python3";

} // namespace

class TestPythonFinite : public QObject {
    Q_OBJECT

private slots:
    void aQTablePolicyIsExplained()
    {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        QProcess p;
        p.start(kPython, {"-B", LTLENS_SOURCE_DIR "/tests/python/lake_q_target.py", dir.path()});
        QVERIFY(p.waitForFinished(120000));
        QVERIFY2(p.exitCode() == 0, p.readAllStandardError().constData());
        const auto r = ltlens::testing::runCli({"exhaustive", dir.filePath("lake4.json"), "--out",
                                                dir.filePath("out"), "--quiet", "--no-store"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        // The Q-learning policy reaches the goal and keeps out of the holes.
        QVERIFY2(r.out.startsWith("best: F(psi_goal) & G(!psi_hole)\n"), qPrintable(r.out));
        // A table of the wrong shape: the 8x8 model's experiment with the 4x4 policy.
        const auto wrong = ltlens::testing::runCli(
            {"exhaustive", LTLENS_SOURCE_DIR "/examples/finite-mdp/frozenlake8x8.json", "--policy",
             dir.filePath("lake4_target.ltp"), "--out", dir.filePath("out2"), "--quiet",
             "--no-store"});
        QCOMPARE(wrong.code, 2);
        QVERIFY2(wrong.err.contains("the table policy has 16 states x 4 actions; the model has 64 x 4"),
                 qPrintable(wrong.err));
    }
};

QTEST_GUILESS_MAIN(TestPythonFinite)
#include "tst_python_finite.moc"
