// The generic exact path (a finite model's product) against capture-the-flag's factored one:
// the same model through both must give the same wKL, returns and rankings.
#include "env/ctf/ctf_environment.h"
#include "env/ctf/ctf_policy.h"
#include "env/ctf/ctf_setup.h"
#include "experiment/experiment.h"
#include "learn/finite_product.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "logic/space.h"
#include "search/exact_evaluator.h"
#include "env/finite_model_check.h"
#include "search/finite_setup.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <QtTest>

using namespace ltlens;

namespace {

const char* const kPaperExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";
const char* const kTinyMap = LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt";

// Both evaluators of one experiment, on the factored product and on the generic one, with the
// same target.
struct Both {
    std::shared_ptr<const env::ctf::CtfModel> model;
    std::shared_ptr<const learn::CtfProduct> factored;
    std::shared_ptr<const learn::FiniteProduct> generic;
    std::unique_ptr<search::ExactEvaluator> a, b;
};

Both both(const Experiment& ex, const Eigen::MatrixXd* target = nullptr)
{
    Both out;
    out.model = search::loadCtfModel(ex);
    out.factored = std::make_shared<learn::CtfProduct>(*out.model, ex.predicates);
    out.generic = std::make_shared<learn::FiniteProduct>(env::ctf::finiteModelOf(out.model),
                                                         env::ctf::featureNames(), ex.predicates);
    const Eigen::MatrixXd t =
        target ? *target
               : policy::ctfLogPolicy(policy::TorchScriptPolicy::load(*ex.target.policy), *out.model);
    out.a = std::make_unique<search::ExactEvaluator>(ex, out.factored, t, std::nullopt);
    out.b = std::make_unique<search::ExactEvaluator>(ex, out.generic, t, std::nullopt);
    return out;
}

} // namespace

class TestFiniteProduct : public QObject {
    Q_OBJECT
private slots:
    void theModelIsAFiniteModel()
    {
        const Experiment ex = loadExperiment(kPaperExperiment);
        const auto model = search::loadCtfModel(ex);
        const auto finite = env::ctf::finiteModelOf(model);
        QCOMPARE(finite->stateCount, 18432);
        QCOMPARE(finite->rowStart.size(), size_t(18432 * 5 + 1));
        // Every row sums to 1, and blue's death is the only way out of the states.
        int deaths = 0;
        for (size_t r = 0; r + 1 < finite->rowStart.size(); ++r) {
            double sum = 0.0;
            for (auto k = finite->rowStart[r]; k < finite->rowStart[r + 1]; ++k) {
                sum += finite->probability[static_cast<size_t>(k)];
                deaths += finite->next[static_cast<size_t>(k)] < 0;
            }
            QVERIFY(std::abs(sum - 1.0) < 1e-12);
        }
        QVERIFY(deaths > 0);
    }

    // 50 seeded classes of the paper's space: the same wKL to 1e-8, return, P(goal), P(trap).
    void fiftyCandidatesAgreeOnThePapersBoard()
    {
        const Experiment ex = loadExperiment(kPaperExperiment);
        const Both p = both(ex);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        std::vector<size_t> order(space.classes().size());
        for (size_t k = 0; k < order.size(); ++k)
            order[k] = k;
        std::shuffle(order.begin(), order.end(), std::mt19937_64(11));
        order.resize(50);
        for (size_t k : order) {
            const auto& e = space.classes()[k].canonical;
            const auto ra = p.a->evaluate(e);
            const auto rb = p.b->evaluate(e);
            QVERIFY2(std::abs(ra.wkl - rb.wkl) <= 1e-8,
                     qPrintable(QString("%1: %2 vs %3")
                                    .arg(QString::fromStdString(ra.spec))
                                    .arg(ra.wkl, 0, 'g', 17)
                                    .arg(rb.wkl, 0, 'g', 17)));
            QVERIFY(std::abs(ra.expectedReturn - rb.expectedReturn) <= 1e-8);
            QVERIFY(std::abs(ra.goalProbability - rb.goalProbability) <= 1e-8);
            QVERIFY(std::abs(ra.trapProbability - rb.trapProbability) <= 1e-8);
            QCOMPARE(ra.evaluatedStates, rb.evaluatedStates);
            QCOMPARE(ra.passedFilter, rb.passedFilter);
        }
    }

    // Every class of a small board, ranked: the same top 10 in the same order.
    void theExhaustiveTopTenIsTheSame()
    {
        nlohmann::json j = {
            {"environment", {{"type", "ctf"}, {"map", kTinyMap}}},
            {"predicates",
             {{{"name", "psi_ba_ra"}, {"feature", "d_ba_ra"}, {"threshold", 1.5}},
              {{"name", "psi_ba_rf"}, {"feature", "d_ba_rf"}, {"threshold", 1.0}},
              {{"name", "psi_ba_bt"}, {"feature", "d_ba_bt"}, {"threshold", 1.0}},
              {{"name", "psi_ra_bf"}, {"feature", "d_ra_bf"}, {"threshold", 1.0}}}},
            {"target", {{"spec", "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)"}}}};
        const Experiment ex = parseExperiment(j.dump(), "tiny.json");
        const auto model = search::loadCtfModel(ex);
        const learn::CtfProduct product(*model, ex.predicates);
        const Eigen::MatrixXd target = search::trainTabularPolicy(
            product, logic::parseExplanation(*ex.target.spec, ex.predicates), ex.learner,
            ex.reward);
        const Both p = both(ex, &target);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        std::vector<search::CandidateEvaluation> ra, rb;
        for (const auto& c : space.classes()) {
            ra.push_back(p.a->evaluate(c.canonical));
            rb.push_back(p.b->evaluate(c.canonical));
        }
        const auto rank = [](std::vector<search::CandidateEvaluation>& r) {
            std::stable_sort(r.begin(), r.end(), [](const auto& x, const auto& y) {
                return x.wkl != y.wkl ? x.wkl < y.wkl : x.spec < y.spec;
            });
        };
        rank(ra);
        rank(rb);
        for (size_t k = 0; k < 10; ++k) {
            QCOMPARE(QString::fromStdString(ra[k].spec), QString::fromStdString(rb[k].spec));
            QVERIFY(std::abs(ra[k].wkl - rb[k].wkl) <= 1e-8);
        }
        QCOMPARE(QString::fromStdString(ra[0].spec),
                 QString::fromStdString(logic::toReference(
                     logic::canonicalize(logic::parseExplanation(*ex.target.spec, ex.predicates)),
                     ex.predicates.names())));
    }

    // A plugin's model that is not one is refused with the field or index.
    void badModelsAreNamed_data()
    {
        QTest::addColumn<int>("fault");
        QTest::addColumn<QString>("message");
        QTest::newRow("row sum") << 0 << "state 0, action 0: the probabilities sum to 0.9";
        QTest::newRow("negative") << 1 << "state 0, action 0: probability -0.5";
        QTest::newRow("successor") << 2 << "state 0, action 0: successor 9 is outside [-1, 3)";
        QTest::newRow("terminal mass") << 3 << "state 2, action 0: a terminal state has outgoing mass";
        QTest::newRow("nan feature") << 4 << "feature 0 of state 1 is NaN";
        QTest::newRow("sizes") << 5 << "rowStart has 6 entries, expected 7 starting at 0";
        QTest::newRow("initial") << 6 << "initial: the probabilities sum to 0.5";
    }
    void badModelsAreNamed()
    {
        QFETCH(int, fault);
        QFETCH(QString, message);
        // 3 states, 2 actions: 0 -> 1 -> 2 (terminal).
        env::FiniteModel m;
        m.stateCount = 3;
        m.actionCount = 2;
        m.rowStart = {0, 1, 2, 3, 4, 4, 4};
        m.next = {1, 0, 2, 1};
        m.probability = {1.0, 1.0, 1.0, 1.0};
        m.initial = {{0, 1.0}};
        m.terminal = {0, 0, 1};
        m.horizon = 10;
        m.featureCount = 1;
        m.featureValues = {2.0, 1.0, 0.0};
        env::validateFiniteModel(m, 1, "chain"); // the sound model passes
        switch (fault) {
        case 0: m.probability[0] = 0.9; break;
        case 1: m.probability[0] = -0.5; break;
        case 2: m.next[0] = 9; break;
        case 3: m.rowStart = {0, 1, 2, 3, 4, 5, 5}, m.next.push_back(0), m.probability.push_back(1.0); break;
        case 4: m.featureValues[1] = std::nan(""); break;
        case 5: m.rowStart.pop_back(); break;
        case 6: m.initial = {{0, 0.5}}; break;
        }
        try {
            env::validateFiniteModel(m, 1, "chain");
            QFAIL("a bad model was accepted");
        } catch (const InputError& e) {
            const QString what = QString::fromStdString(e.what());
            QVERIFY2(what.startsWith("chain: finite model: " + message), qPrintable(what));
        }
    }

    void anUnknownFeatureIsNamed()
    {
        const Experiment ex = loadExperiment(kPaperExperiment);
        const auto finite = env::ctf::finiteModelOf(search::loadCtfModel(ex));
        QVERIFY_THROWS_EXCEPTION(InputError,
                                 learn::FiniteProduct(finite, {"d_ba_ra"}, ex.predicates));
    }
};

QTEST_APPLESS_MAIN(TestFiniteProduct)
#include "tst_finite_product.moc"
