// The bundled finite-MDP examples (FrozenLake 8x8 and CliffWalking): for five formulas each, a
// target trained at another temperature than the search's is explained by its own formula or an
// exact twin of it, by the exhaustive ranking and by the 10-start search alike.
#include "support/json_file.h"
#include "support/run_cli.h"

#include <nlohmann/json.hpp>

#include <set>

#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;
using json = nlohmann::json;

namespace {

const QString kExamples = LTLENS_SOURCE_DIR "/examples/finite-mdp/";

// The canonical keys of the answer's exact twins (the answer among them).
std::set<std::string> twinsOf(const json& results)
{
    std::set<std::string> keys;
    for (const json& t : results.at("twins"))
        keys.insert(t.at("canonical").get<std::string>());
    return keys;
}

} // namespace

class TestFiniteExamples : public QObject {
    Q_OBJECT

    QTemporaryDir m_dir;

    json run(const QStringList& args, const QString& out)
    {
        const auto r = testing::runCli(args + QStringList{"--out", out, "--quiet", "--no-store"});
        if (r.code != 0)
            qWarning("%s", qPrintable(r.err));
        return r.code == 0 ? testing::readJson(out + "/results.json") : json();
    }

private slots:
    void initTestCase() { QVERIFY(m_dir.isValid()); }

    void eachTargetIsExplainedByItsFormulaOrATwin_data()
    {
        QTest::addColumn<QString>("experiment");
        QTest::addColumn<QString>("spec");
        const QString lake = "frozenlake8x8.json", cliff = "cliffwalking.json";
        QTest::newRow("lake goal") << lake << "F(psi_goal) & G(!psi_hole)";
        QTest::newRow("lake near") << lake << "F(psi_near) & G(!psi_hole)";
        QTest::newRow("lake hole") << lake << "F(psi_hole) & G(!psi_near)";
        QTest::newRow("lake safe near") << lake << "F(psi_near & !psi_edge) & G(!psi_hole)";
        QTest::newRow("lake edge") << lake << "F(psi_edge) & G(!psi_hole)";
        QTest::newRow("cliff safe path") << cliff << "F(psi_goal) & G(!psi_edge | psi_home)";
        QTest::newRow("cliff low path") << cliff << "F(psi_goal) & G(!psi_top)";
        QTest::newRow("cliff top") << cliff << "F(psi_top) & G(!psi_edge | psi_home)";
        // The goal lies on the bottom row: psi_goal & psi_home is psi_goal, an exact twin.
        QTest::newRow("cliff twin") << cliff << "F(psi_goal & psi_home) & G(!psi_top)";
        QTest::newRow("cliff edge") << cliff << "F(psi_edge & !psi_home) & G(!psi_top)";
    }

    void eachTargetIsExplainedByItsFormulaOrATwin()
    {
        QFETCH(QString, experiment);
        QFETCH(QString, spec);
        const QString file = kExamples + experiment;
        const QString policy = m_dir.filePath(QString::number(qHash(spec + experiment)) + ".ltp");
        const auto train = testing::runCli({"train-target", file, "--spec", spec, "--set",
                                            "learner.temperature=0.01", "--set",
                                            "learner.calibrate_temperature=false", "--out", policy});
        QVERIFY2(train.code == 0, qPrintable(train.err));
        const json all = run({"exhaustive", file, "--policy", policy}, m_dir.filePath("all"));
        QVERIFY(!all.is_null());
        const auto twins = twinsOf(all);
        std::string target;
        for (const json& e : all.at("evaluations"))
            if (e.at("spec") == all.at("target_spec"))
                target = e.at("canonical").get<std::string>();
        QVERIFY2(!target.empty(), "the target's formula is in the space");
        QVERIFY2(twins.count(target) == 1,
                 qPrintable("exhaustive answered " +
                            QString::fromStdString(all.at("best").at("spec").get<std::string>())));
        const json search = run({"search", file, "--policy", policy, "--set",
                                 "search.strategy=paper"},
                                m_dir.filePath("search"));
        QCOMPARE(search.at("strategy").get<std::string>(), std::string("paper"));
        QVERIFY(!search.is_null());
        const std::string answer = search.at("best").at("canonical").get<std::string>();
        QVERIFY2(twins.count(answer) == 1,
                 qPrintable("the search answered " +
                            QString::fromStdString(search.at("best").at("spec").get<std::string>())));
    }
};

QTEST_GUILESS_MAIN(TestFiniteExamples)
#include "tst_finite_examples.moc"
