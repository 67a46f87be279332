// The built-in simulator environments give the figures they gave before they moved behind the
// environment registry and the generic product task (measured at commit 722df14, the last one
// with per-environment tasks and evaluators): the same wKL, return and evaluated states at fixed
// seeds, on small budgets. Any change to a simulator, to the product task or to the evaluator
// that moves a figure shows here. The two SAC returns moved on 2026-12-22, when rollouts began to
// execute tanh of a squashing policy's mean (SAC's own action) instead of the clipped mean.
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "policy/policy_file.h"
#include "search/run_setup.h"
#include "support/small_rl_budget.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <QtTest>

using namespace ltlens;

namespace {

const std::string kResources = LTLENS_SOURCE_DIR "/resources/";

const std::vector<std::string> kSac = {"learner.type=sac",          "learner.sac.steps=1500",
                                       "learner.sac.learning_starts=500", "learner.sac.batch=64",
                                       "learner.sac.hidden=[32,32]", "evaluation.samples=200",
                                       "evaluation.episodes=8"};

bool close(double a, double b)
{
    return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

} // namespace

class TestBuiltinFigures : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { policy::trustAllPolicyCode(true); } // the shipped TorchScript targets

    void figuresAreUnchanged_data()
    {
        QTest::addColumn<QString>("experiment");
        QTest::addColumn<QString>("policy"); // empty: trained for target.spec
        QTest::addColumn<QStringList>("extra");
        QTest::addColumn<QString>("spec");
        QTest::addColumn<double>("wkl");
        QTest::addColumn<double>("expectedReturn");
        QTest::addColumn<int>("evaluated");
        const auto list = [](const std::vector<std::string>& v) {
            QStringList out;
            for (const auto& s : v)
                out << QString::fromStdString(s);
            return out;
        };
        const QStringList small = list(testing::kSmallRlBudget);
        QTest::newRow("parking, policy file")
            << "parking_paper.json" << "parking_target.pt" << small
            << "F(psi_g) & G(!psi_o & !psi_w)" << 84.81759175079137 << -13.896159526761314 << 300;
        QTest::newRow("parking, all states")
            << "parking_paper.json" << "parking_target.pt"
            << (small + QStringList{"evaluation.states=all"}) << "F(psi_g) & G(!psi_o)"
            << 84.45345087832975 << -11.92794273531894 << 300;
        QTest::newRow("parking, trained target")
            << "parking_paper.json" << "" << small << "F(psi_g) & G(!psi_w)"
            << 0.0001427931391245349 << -25.934594521210204 << 300;
        QTest::newRow("parking, SAC with HER")
            << "parking_paper.json" << "parking_target.pt"
            << (list(kSac) + QStringList{"learner.sac.her=true"})
            << "F(psi_g) & G(!psi_o & !psi_w)" << 77.56042217292068 << -8.1634800363393509 << 200;
        QTest::newRow("navigation, policy file")
            << "navigation_ltl.json" << "navigation_ltl_target.pt" << small
            << "F(psi_gl) & G(!psi_hz)" << 1.8375496274073186 << -5.952714643199824 << 300;
        QTest::newRow("navigation, reward target")
            << "navigation_reward.json" << "navigation_reward_target.pt" << small
            << "F(psi_gl) & G(!psi_hz & !psi_vs)" << 6.072078474987474 << -5.676275605393687
            << 272;
        QTest::newRow("navigation, trained target")
            << "navigation_ltl.json" << ""
            << (small + QStringList{"trained-target=F(psi_gl) & G(!psi_vs)"})
            << "F(psi_gl) & G(!psi_hz)" << 0.00025903395732516563 << -5.952714643199824 << 300;
        QTest::newRow("navigation, SAC")
            << "navigation_ltl.json" << "navigation_ltl_target.pt" << list(kSac)
            << "F(psi_gl) & G(!psi_hz)" << 1.8110119455906186 << -5.3512304754328426 << 200;
    }

    void figuresAreUnchanged()
    {
        QFETCH(QString, experiment);
        QFETCH(QString, policy);
        QFETCH(QStringList, extra);
        QFETCH(QString, spec);
        QFETCH(double, wkl);
        QFETCH(double, expectedReturn);
        QFETCH(int, evaluated);
        // "trained-target=SPEC" replaces the experiment's target by a training for SPEC.
        std::vector<std::string> overrides;
        std::optional<std::string> trainedTarget;
        for (const auto& s : extra) {
            if (s.startsWith("trained-target="))
                trainedTarget = s.mid(15).toStdString();
            else
                overrides.push_back(s.toStdString());
        }
        const std::string path = kResources + "experiments/" + experiment.toStdString();
        std::ifstream in(path);
        nlohmann::json text = nlohmann::json::parse(in);
        if (trainedTarget)
            text["target"] = {{"spec", *trainedTarget}};
        const Experiment ex = parseExperiment(text.dump(), path, overrides);
        std::optional<std::filesystem::path> file;
        if (!policy.isEmpty())
            file = kResources + "policies/" + policy.toStdString();
        const auto setup = search::prepareRun(ex, file);
        const auto e = setup.evaluator->evaluate(
            logic::parseExplanation(spec.toStdString(), ex.predicates));
        QCOMPARE(e.evaluatedStates, evaluated);
        QVERIFY2(close(e.wkl, wkl), qPrintable(QString::number(e.wkl, 'g', 17)));
        QVERIFY2(close(e.expectedReturn, expectedReturn),
                 qPrintable(QString::number(e.expectedReturn, 'g', 17)));
    }
};

QTEST_GUILESS_MAIN(TestBuiltinFigures)
#include "tst_builtin_figures.moc"
