// The Python point mass (examples/python) against the C++ plugin it ports: the same target policy,
// the same formulas and learner seeds. One training per seed and formula is too noisy for the
// answers of one search to agree even between two seeds of the plugin (docs/performance.md,
// "Python environments"), so the test compares the replicates: both rank the two
// formulas the target satisfies below the one it does not by their median wKL over the seeds, and
// the Python port's median wKL of each formula lies within the plugin's replicate range (widened
// by 0.05).
#include "support/run_cli.h"

#include <algorithm>
#include <map>
#include <vector>

#include <QProcessEnvironment>
#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;

namespace {

const QString kPlugin = LTLENS_SOURCE_DIR "/examples/environments/point_mass/point_mass.json";
const QString kPython = LTLENS_SOURCE_DIR "/examples/python/point_mass.json";
const QStringList kFormulas{"F(psi_goal) & G(!psi_obs)",
                            "F(psi_goal&!psi_wall) & G(!psi_obs|psi_slow)",
                            "F(psi_slow) & G(!psi_goal|!psi_obs|!psi_wall)"};

double wklOf(const QString& out)
{
    for (const QString& line : out.split('\n'))
        if (line.startsWith("wkl: "))
            return line.mid(5).toDouble();
    return -1.0;
}

} // namespace

class TestPythonPointMass : public QObject {
    Q_OBJECT
private slots:
    void initTestCase()
    {
        QVERIFY(m_dir.isValid());
        qputenv("LTLENS_PLUGIN_PATH", QByteArray(LTLENS_TEST_PLUGIN_DIR));
        const auto r = testing::runCli({"train-target", kPlugin, "--spec", kFormulas[0], "--out",
                                        m_dir.filePath("target.ltp"), "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
    }

    void thePortScoresLikeThePlugin()
    {
        std::map<QString, std::vector<double>> plugin, python;
        for (int seed = 1; seed <= 3; ++seed) {
            std::vector<double> p, q;
            for (const QString& f : kFormulas) {
                for (const auto& [file, into] : {std::pair{kPlugin, &p}, std::pair{kPython, &q}}) {
                    const auto r = testing::runCli(
                        {"evaluate", file, "--policy", m_dir.filePath("target.ltp"), "--spec", f,
                         "--set", "learner.seed=" + QString::number(seed)},
                        300000);
                    QVERIFY2(r.code == 0, qPrintable(r.err));
                    into->push_back(wklOf(r.out));
                    QVERIFY(into->back() >= 0.0);
                }
                plugin[f].push_back(p.back());
                python[f].push_back(q.back());
            }
            qInfo("seed %d: plugin %.3f %.3f %.3f, python %.3f %.3f %.3f", seed, p[0], p[1], p[2],
                  q[0], q[1], q[2]);
        }
        const auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        for (auto* scores : {&plugin, &python}) {
            auto& w = *scores;
            QVERIFY(median(w[kFormulas[0]]) < median(w[kFormulas[2]]));
            QVERIFY(median(w[kFormulas[1]]) < median(w[kFormulas[2]]));
        }
        for (const QString& f : kFormulas) {
            auto q = python[f];
            std::sort(q.begin(), q.end());
            const auto [lo, hi] = std::minmax_element(plugin[f].begin(), plugin[f].end());
            QVERIFY2(
                q[1] >= *lo - 0.05 && q[1] <= *hi + 0.05,
                qPrintable(
                    f +
                    QString(": python median %1, plugin [%2, %3]").arg(q[1]).arg(*lo).arg(*hi)));
        }
    }

private:
    QTemporaryDir m_dir;
};

QTEST_GUILESS_MAIN(TestPythonPointMass)
#include "tst_python_point_mass.moc"
