// The evaluator on the paper's experiment: the solver's default tolerance is tight enough that
// no ranking moves when it is tightened by three orders of magnitude.
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "logic/space.h"
#include "search/exact_evaluator.h"
#include "env/ctf/ctf_setup.h"

#include <cmath>

#include <QtTest>

using namespace ltlens;

namespace {

const char* const kPaperExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";
const char* const kTargetSpec = "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)";

} // namespace

class TestExactEvaluator : public QObject {
    Q_OBJECT
private slots:
    void rankingsDoNotMoveWithATighterTolerance()
    {
        const Experiment loose = loadExperiment(kPaperExperiment);
        const Experiment tight = loadExperiment(kPaperExperiment, {"learner.tolerance=1e-13"});
        QCOMPARE(loose.learner.tolerance, 1e-10);
        const auto a = search::prepareCtf(loose);
        const auto b = search::prepareCtf(tight);
        const logic::ExplanationSpace space(loose.spaceOptions(), loose.predicates.names());

        // Every 32nd class and the target, near the top and far from it.
        std::vector<logic::Explanation> sample;
        for (size_t k = 0; k < space.classes().size(); k += 32)
            sample.push_back(space.classes()[k].canonical);
        sample.push_back(logic::parseExplanation(kTargetSpec, loose.predicates));
        std::vector<double> wa, wb;
        int looseSweeps = 0, tightSweeps = 0;
        for (const auto& e : sample) {
            const auto ra = a.evaluator->evaluate(e);
            const auto rb = b.evaluator->evaluate(e);
            QVERIFY(ra.converged && rb.converged);
            QCOMPARE(ra.passedFilter, rb.passedFilter);
            looseSweeps += ra.sweeps;
            tightSweeps += rb.sweeps;
            wa.push_back(ra.wkl);
            wb.push_back(rb.wkl);
            QVERIFY2(std::abs(ra.wkl - rb.wkl) <= 1e-6 * std::max(1e-12, rb.wkl),
                     qPrintable(QString("%1: %2 vs %3")
                                    .arg(QString::fromStdString(ra.spec))
                                    .arg(ra.wkl)
                                    .arg(rb.wkl)));
        }
        QVERIFY(tightSweeps > looseSweeps); // the tighter solve did more work
        // Every pair that the tight solve tells apart by more than 1e-6 keeps its order.
        for (size_t i = 0; i < wb.size(); ++i)
            for (size_t j = i + 1; j < wb.size(); ++j)
                if (std::abs(wb[i] - wb[j]) > 1e-6 * std::max(wb[i], wb[j]))
                    QCOMPARE(wa[i] < wa[j], wb[i] < wb[j]);
        // And the target is the best of the sample under both.
        QCOMPARE(std::min_element(wa.begin(), wa.end()) - wa.begin(),
                 static_cast<long>(wa.size() - 1));
        QCOMPARE(std::min_element(wb.begin(), wb.end()) - wb.begin(),
                 static_cast<long>(wb.size() - 1));
    }

    // A breakdown solves the candidate anyway; the evaluation it carries is the one evaluate()
    // gives (the explorer shows it without a second solve), and its contributions sum to wKL.
    void aBreakdownCarriesTheCandidatesEvaluation()
    {
        const Experiment ex = loadExperiment(kPaperExperiment);
        const auto setup = search::prepareCtf(ex);
        for (const char* spec : {kTargetSpec, "F(psi_ba_rf) & G(!psi_ba_ra)"}) {
            const auto e = logic::parseExplanation(spec, ex.predicates);
            const auto r = setup.evaluator->evaluate(e);
            const auto b = setup.evaluator->breakdown(e);
            QVERIFY(b.evaluation);
            QCOMPARE(b.evaluation->key, r.key);
            QCOMPARE(b.evaluation->wkl, r.wkl);
            QCOMPARE(b.evaluation->expectedReturn, r.expectedReturn);
            QCOMPARE(b.evaluation->passedFilter, r.passedFilter);
            QCOMPARE(b.evaluation->evaluatedStates, int(b.states.size()));
            double sum = 0.0;
            for (double c : b.contribution)
                sum += c;
            QVERIFY(std::abs(sum - r.wkl) < 1e-9 * std::max(1.0, r.wkl));
        }
    }
};

QTEST_GUILESS_MAIN(TestExactEvaluator)
#include "tst_ctf_evaluator.moc"
