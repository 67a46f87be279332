// The optimality gap (evaluation.score = optimality-gap): the target's soft Q-function under a
// candidate's product, one soft improvement step, and the KL of the target to it.
#include "env/ctf/ctf_environment.h"
#include "env/ctf/ctf_setup.h"
#include "experiment/experiment.h"
#include "learn/finite_product.h"
#include "logic/parser.h"
#include "logic/space.h"
#include "search/exact_evaluator.h"
#include "search/finite_setup.h"
#include "search/optimality_gap.h"
#include "store/run_json.h"
#include "store/run_store.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <QtTest>

using namespace ltlens;

namespace {

const char* const kTinyMap = LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt";
const char* const kTargetSpec = "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)";
constexpr double kTargetTemperature = 0.02;

nlohmann::json tinyExperiment()
{
    return {{"environment", {{"type", "ctf"}, {"map", kTinyMap}}},
            {"predicates",
             {{{"name", "psi_ba_ra"}, {"feature", "d_ba_ra"}, {"threshold", 1.5}},
              {{"name", "psi_ba_rf"}, {"feature", "d_ba_rf"}, {"threshold", 1.0}},
              {{"name", "psi_ba_bt"}, {"feature", "d_ba_bt"}, {"threshold", 1.0}},
              {{"name", "psi_ra_bf"}, {"feature", "d_ra_bf"}, {"threshold", 1.0}}}},
            {"target", {{"spec", kTargetSpec}}},
            {"evaluation", {{"score", "optimality-gap"}}}};
}

// The tiny board with a target trained by soft value iteration at kTargetTemperature, which is
// not the candidates' temperature (0.003).
struct Tiny {
    Experiment ex;
    std::shared_ptr<const env::ctf::CtfModel> model;
    std::shared_ptr<const learn::CtfProduct> product;
    Eigen::MatrixXd target;

    explicit Tiny(const nlohmann::json& j = tinyExperiment())
        : ex(parseExperiment(j.dump(), "tiny.json"))
        , model(search::loadCtfModel(ex))
        , product(std::make_shared<learn::CtfProduct>(*model, ex.predicates))
    {
        LearnerConfig hot = ex.learner;
        hot.temperature = kTargetTemperature;
        target = search::trainTabularPolicy(
            *product, logic::parseExplanation(kTargetSpec, ex.predicates), hot, ex.reward);
    }

    search::ExactEvaluator evaluator(double gapTemperature = 0.0) const
    {
        Experiment e = ex;
        e.evaluation.gapTemperature = gapTemperature;
        return search::ExactEvaluator(e, product, target, std::nullopt);
    }

    logic::Explanation spec(const char* text) const
    {
        return logic::parseExplanation(text, ex.predicates);
    }
};

// Policy evaluation by plain iteration on the explicit MDP: the reference for evaluatePolicy.
Eigen::MatrixXd referenceQ(const learn::TabularMdp& mdp, const Eigen::MatrixXd& policy,
                           const Eigen::VectorXd& cost, double gamma)
{
    Eigen::VectorXd v = Eigen::VectorXd::Zero(mdp.stateCount);
    Eigen::MatrixXd q(mdp.stateCount, mdp.actionCount);
    for (int sweep = 0; sweep < 6000; ++sweep) {
        for (int s = 0; s < mdp.stateCount; ++s)
            for (int a = 0; a < mdp.actionCount; ++a) {
                double sum = 0.0;
                for (const auto& o : mdp.at(s, a))
                    sum += o.probability * (o.reward + (o.terminal ? 0.0 : gamma * v(o.next)));
                q(s, a) = sum;
            }
        for (int s = 0; s < mdp.stateCount; ++s)
            v(s) = q.row(s).dot(policy.row(s)) - (cost.size() ? cost(s) : 0.0);
    }
    return q;
}

} // namespace

class TestOptimalityGap : public QObject {
    Q_OBJECT
private slots:
    // Both products' policy evaluation against plain iteration on the explicit MDP, with and
    // without a cost per visit.
    void policyEvaluationIsTheLinearFixedPoint()
    {
        const Tiny t;
        const auto labels = t.product->label(t.spec(kTargetSpec), t.ex.reward);
        const Eigen::MatrixXd policy = t.target.array().exp().matrix();
        Eigen::VectorXd cost = Eigen::VectorXd::LinSpaced(t.product->stateCount(), 0.0, 0.01);
        const learn::FiniteProduct generic(env::ctf::finiteModelOf(t.model),
                                           env::ctf::featureNames(), t.ex.predicates);
        const learn::FixedPointConfig solver;
        for (const Eigen::VectorXd& c : {Eigen::VectorXd(), cost}) {
            const Eigen::MatrixXd expected =
                referenceQ(t.product->toTabular(labels), policy, c, 0.99);
            learn::FixedPointStats stats;
            const Eigen::MatrixXd factored =
                t.product->evaluatePolicy(labels, policy, c, 0.99, solver, &stats);
            QVERIFY(stats.converged);
            const Eigen::MatrixXd viaRows = generic.evaluatePolicy(labels, policy, c, 0.99, solver);
            QVERIFY2((factored - expected).cwiseAbs().maxCoeff() < 1e-8,
                     qPrintable(QString::number((factored - expected).cwiseAbs().maxCoeff())));
            QVERIFY((viaRows - expected).cwiseAbs().maxCoeff() < 1e-8);
            QVERIFY(expected.cwiseAbs().maxCoeff() > 0.1); // not a vacuous comparison
        }
    }

    // A target soft-optimal for its formula is the fixed point of the improvement step: gap 0 at
    // its own temperature, which the fit recovers; at another temperature it is not.
    void aSoftOptimalTargetIsAFixedPoint()
    {
        const Tiny t;
        const auto fitted = t.evaluator().evaluate(t.spec(kTargetSpec));
        QVERIFY(fitted.rankedByGap);
        Experiment paper = t.ex;
        paper.evaluation.score = ScoreKind::Wkl;
        const auto byWkl = search::ExactEvaluator(paper, t.product, t.target, std::nullopt)
                               .evaluate(t.spec(kTargetSpec));
        QCOMPARE(fitted.wkl, byWkl.wkl); // the paper's score comes with it
        QVERIFY2(fitted.gap < 1e-10, qPrintable(QString::number(fitted.gap)));
        QVERIFY2(std::abs(fitted.gapTemperature / kTargetTemperature - 1.0) < 1e-6,
                 qPrintable(QString::number(fitted.gapTemperature, 'g', 12)));
        QCOMPARE(fitted.utility, -fitted.gap);
        const auto own = t.evaluator(kTargetTemperature).evaluate(t.spec(kTargetSpec));
        QVERIFY(own.gap < 1e-10);
        QCOMPARE(own.gapTemperature, kTargetTemperature);
        const auto colder = t.evaluator(0.005).evaluate(t.spec(kTargetSpec));
        QVERIFY2(colder.gap > 1e-3, qPrintable(QString::number(colder.gap)));
    }

    // A target that prefers the actions its own Q-values rank lowest: no temperature makes the
    // reward predict its actions, so the fit runs to its hot bound (the CLI warns of it).
    void anAntiOptimalTargetRunsTheFitToItsBound()
    {
        const Tiny t;
        Eigen::MatrixXd anti = -t.target;
        for (Eigen::Index s = 0; s < anti.rows(); ++s) {
            const double m = anti.row(s).maxCoeff();
            anti.row(s).array() -= m + std::log((anti.row(s).array() - m).exp().sum());
        }
        const search::ExactEvaluator evaluator(t.ex, t.product, anti, std::nullopt);
        const auto e = evaluator.evaluate(t.spec(kTargetSpec));
        QVERIFY2(e.gapTemperature >= search::kMaxGapTemperature * (1.0 - 1e-9),
                 qPrintable(QString::number(e.gapTemperature)));
        QVERIFY(e.gap > 0.1);
    }

    // The fit minimises the gap over the temperature: no temperature on a grid does better, for
    // 25 seeded classes.
    void theFitIsTheBestTemperature()
    {
        const Tiny t;
        const logic::ExplanationSpace space(t.ex.spaceOptions(), t.ex.predicates.names());
        std::vector<size_t> order(space.classes().size());
        for (size_t k = 0; k < order.size(); ++k)
            order[k] = k;
        std::shuffle(order.begin(), order.end(), std::mt19937_64(5));
        order.resize(25);
        const auto fit = t.evaluator();
        int decisive = 0;
        for (size_t k : order) {
            const auto& e = space.classes()[k].canonical;
            const auto best = fit.evaluate(e);
            if (best.evaluatedStates == 0)
                continue;
            double gridBest = std::numeric_limits<double>::infinity();
            for (double tau = 1e-4; tau < 10.0; tau *= 1.6)
                gridBest = std::min(gridBest, t.evaluator(tau).evaluate(e).gap);
            QVERIFY2(best.gap <= gridBest + 1e-12,
                     qPrintable(QString("%1: fitted %2 > grid %3")
                                    .arg(QString::fromStdString(best.spec))
                                    .arg(best.gap)
                                    .arg(gridBest)));
            decisive += best.gap < 0.999 * gridBest;
        }
        QVERIFY(decisive > 0); // the fit finds what a grid misses
    }

    // Every class of the tiny board ranked by the gap: the target's formula (or an exact twin)
    // first, far ahead of the typical candidate. The return filter is the paper's: it judges the
    // formula's soft-optimal policy, not the target.
    void theTargetsFormulaRanksFirst()
    {
        const Tiny t;
        const auto fit = t.evaluator();
        Experiment paperExperiment = t.ex;
        paperExperiment.evaluation.score = ScoreKind::Wkl;
        const search::ExactEvaluator paper(paperExperiment, t.product, t.target, std::nullopt);
        const logic::ExplanationSpace space(t.ex.spaceOptions(), t.ex.predicates.names());
        const auto own = fit.evaluate(t.spec(kTargetSpec));
        int better = 0;
        std::vector<double> passed;
        for (const auto& c : space.classes()) {
            const auto e = fit.evaluate(c.canonical);
            const auto w = paper.evaluate(c.canonical);
            QCOMPARE(e.passedFilter, w.passedFilter);
            QCOMPARE(e.expectedReturn, w.expectedReturn);
            better += e.passedFilter && e.gap < own.gap - 1e-12;
            if (e.passedFilter)
                passed.push_back(e.gap);
        }
        QCOMPARE(better, 0);
        QVERIFY(passed.size() > 20);
        std::nth_element(passed.begin(), passed.begin() + passed.size() / 2, passed.end());
        const double median = passed[passed.size() / 2];
        QVERIFY2(median > 100.0 * std::max(own.gap, 1e-6), qPrintable(QString::number(median)));
    }

    // The inspector's breakdown: per-state KL(target || improved) summing to the gap, and the
    // paper's wKL beside it.
    void theBreakdownShowsBothScores()
    {
        const Tiny t;
        const auto fit = t.evaluator();
        const auto e = t.spec("F(psi_ba_rf) & G(!psi_ba_ra | psi_ba_bt)");
        const auto b = fit.breakdown(e);
        QVERIFY(b.evaluation);
        double sum = 0.0;
        for (double c : b.contribution)
            sum += c;
        QVERIFY(std::abs(sum - b.evaluation->gap) < 1e-12);
        Experiment paper = t.ex;
        paper.evaluation.score = ScoreKind::Wkl;
        const auto wkl =
            search::ExactEvaluator(paper, t.product, t.target, std::nullopt).evaluate(e).wkl;
        QVERIFY(std::abs(b.evaluation->wkl - wkl) < 1e-12);
    }

    void settingsAreChecked()
    {
        const auto message = [](nlohmann::json j) {
            try {
                parseExperiment(j.dump(), "x.json");
            } catch (const InputError& e) {
                return QString::fromUtf8(e.what());
            }
            return QString();
        };
        auto j = tinyExperiment();
        j["evaluation"]["score"] = "regret";
        QCOMPARE(message(j),
                 QString("x.json: evaluation.score: unknown score 'regret' (known: wkl, "
                         "optimality-gap)"));
        j["evaluation"]["score"] = "optimality-gap";
        for (const nlohmann::json& bad : {nlohmann::json(0.0), nlohmann::json(-1.0),
                                          nlohmann::json("cold"), nlohmann::json(true)}) {
            j["evaluation"]["gap_temperature"] = bad;
            QVERIFY2(message(j).startsWith("x.json: evaluation.gap_temperature: expected \"fit\""),
                     qPrintable(message(j)));
        }
        j["evaluation"]["gap_temperature"] = "fit";
        QCOMPARE(message(j), QString());
        j["evaluation"]["gap_temperature"] = 0.01;
        QCOMPARE(parseExperiment(j.dump(), "x.json").evaluation.gapTemperature, 0.01);
        // Written back as read, so that a saved experiment reproduces the run.
        QCOMPARE(toJson(parseExperiment(j.dump(), "x.json"))["evaluation"]["gap_temperature"],
                 nlohmann::json(0.01));

        const Experiment nav =
            loadExperiment(LTLENS_SOURCE_DIR "/resources/experiments/navigation_ltl.json");
        // A simulator estimates the gap by branching (tst_sampled_gap).
        QVERIFY(loadExperiment(LTLENS_SOURCE_DIR "/resources/experiments/navigation_ltl.json",
                               {"evaluation.score=optimality-gap"})
                    .evaluation.score == ScoreKind::OptimalityGap);
        QVERIFY(nav.evaluation.score == ScoreKind::Wkl);
    }

    // The score is part of the store key, and the paper's keys did not change; results keep the
    // gap when read back.
    void theScoreIsKeyedAndKept()
    {
        const Tiny t;
        Experiment paper = t.ex;
        paper.evaluation.score = ScoreKind::Wkl;
        paper.evaluation.gapTemperature = 0.0;
        const auto gapContext = store::evaluationContext(t.ex);
        const auto paperContext = store::evaluationContext(paper);
        QVERIFY(gapContext.contextHash != paperContext.contextHash);
        Experiment fixed = t.ex;
        fixed.evaluation.gapTemperature = 0.01;
        QVERIFY(store::evaluationContext(fixed).contextHash != gapContext.contextHash);
        // A paper experiment's key ignores the gap's temperature: it is not used.
        Experiment paperFixed = paper;
        paperFixed.evaluation.gapTemperature = 0.01;
        QCOMPARE(store::evaluationContext(paperFixed).contextHash, paperContext.contextHash);

        const auto e = t.evaluator().evaluate(t.spec("F(psi_ba_rf) & G(!psi_ba_ra)"));
        const auto names = t.ex.predicates.names();
        const auto back =
            store::evaluationFromJson(store::evaluationJson(e, names), names, "evaluation");
        QVERIFY(back.rankedByGap);
        QCOMPARE(back.gap, e.gap);
        QCOMPARE(back.gapTemperature, e.gapTemperature);
        QCOMPARE(back.wkl, e.wkl);
        QCOMPARE(back.rankedScore(), e.gap);
        // A record that names an unknown score, or a gap run's record without its gap.
        const auto refusal = [&](nlohmann::json j) {
            try {
                store::evaluationFromJson(j, names, "bad.json: evaluations[0]");
            } catch (const InputError& x) {
                return QString::fromUtf8(x.what());
            }
            return QString();
        };
        auto j = store::evaluationJson(e, names);
        j["score"] = "regret";
        QCOMPARE(refusal(j), QString("bad.json: evaluations[0].score: unknown score 'regret' "
                                     "(known: wkl, optimality-gap)"));
        j = store::evaluationJson(e, names);
        j["gap"] = nullptr;
        QCOMPARE(refusal(j), QString("bad.json: evaluations[0].gap: expected a number for a run "
                                     "ranked by the gap"));
    }
};

QTEST_GUILESS_MAIN(TestOptimalityGap)
#include "tst_optimality_gap.moc"
