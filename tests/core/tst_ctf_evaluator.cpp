// The evaluator on the paper's experiment: the solver's default tolerance is tight enough that
// no ranking moves when it is tightened by three orders of magnitude.
#include "env/ctf/ctf_setup.h"
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "logic/space.h"
#include "search/exact_evaluator.h"
#include "search/learner_factory.h"

#include <cmath>
#include <optional>
#include <unordered_map>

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

    // A solve started from a neighbour's converged values lands within the solver's reach of
    // the solve from zero: both lie within tolerance / (1 - gamma) of the fixed point. 200
    // classes, each warm-started from its first neighbour.
    void warmStartsLandWhereColdStartsLand()
    {
        const Experiment ex = loadExperiment(kPaperExperiment);
        const auto setup = search::prepareCtf(ex);
        const auto& product = *setup.product;
        const auto config = search::softViConfig(ex.learner);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        const double bound = 2.0 * config.solver.tolerance / (1.0 - config.gamma);
        double worstValue = 0.0;
        int warmSweeps = 0, coldSweeps = 0;
        for (size_t k = 0; k < 200; ++k) {
            const auto& e = space.classes()[(k * 7) % space.classes().size()].canonical;
            const auto neighbour = logic::neighbourhood(e, space.options()).front();
            const auto from = product.solve(product.label(neighbour, ex.reward), config).values;
            const auto labels = product.label(e, ex.reward);
            const auto cold = product.solve(labels, config);
            const auto warm = product.solve(labels, config, {}, &from);
            QVERIFY(cold.stats.converged && warm.stats.converged);
            worstValue =
                std::max(worstValue, (warm.values - cold.values).lpNorm<Eigen::Infinity>());
            warmSweeps += warm.stats.iterations;
            coldSweeps += cold.stats.iterations;
        }
        qInfo("values: largest difference %.3g (bound %.3g); sweeps warm %d, cold %d", worstValue,
              bound, warmSweeps, coldSweeps);
        QVERIFY2(worstValue <= bound, qPrintable(QString::number(worstValue)));
    }

    // Through the evaluator (learner.warm_start on): every wKL within the band that tightening
    // the tolerance a thousandfold moves it (rankingsDoNotMoveWithATighterTolerance).
    void warmStartedEvaluationsKeepTheirWkl()
    {
        const Experiment cold = loadExperiment(kPaperExperiment);
        const Experiment warm = loadExperiment(
            kPaperExperiment, {"learner.warm_start=true", "learner.share_twins=false"});
        QVERIFY(!cold.learner.warmStart && warm.learner.warmStart);
        const auto a = search::prepareCtf(cold);
        const auto b = search::prepareCtf(warm);
        const logic::ExplanationSpace space(cold.spaceOptions(), cold.predicates.names());
        double worst = 0.0;
        for (size_t k = 0; k < 200; ++k) {
            const auto& e = space.classes()[(k * 7) % space.classes().size()].canonical;
            search::SolverStatePtr from, own;
            b.evaluator->evaluateFrom(logic::neighbourhood(e, space.options()).front(), nullptr,
                                      &from);
            QVERIFY(from); // warm starts keep the solver's values
            const auto rc = a.evaluator->evaluate(e);
            const auto rw = b.evaluator->evaluateFrom(e, from, &own);
            QCOMPARE(rc.passedFilter, rw.passedFilter);
            worst = std::max(worst, std::abs(rc.wkl - rw.wkl) / std::max(1e-12, rc.wkl));
        }
        qInfo("wKL: largest relative difference %.3g", worst);
        QVERIFY2(worst <= 1e-6, qPrintable(QString::number(worst)));
        search::SolverStatePtr none;
        a.evaluator->evaluateFrom(space.classes().front().canonical, nullptr, &none);
        QVERIFY(!none); // without warm starts nothing is kept
    }

    // Two classes whose products are the same MDP: the second copies the first's numbers, which
    // are the numbers it gets on its own.
    void twinsCopyTheFirstTwinsNumbers()
    {
        const Experiment ex = loadExperiment(kPaperExperiment);
        const auto setup = search::prepareCtf(ex);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        const auto bytesOf = [&](const logic::Explanation& e) {
            const auto labels = setup.product->label(e, ex.reward);
            std::string bytes(reinterpret_cast<const char*>(labels.arrival.data()),
                              labels.arrival.size());
            bytes.append(reinterpret_cast<const char*>(labels.reward.data()),
                         sizeof(double) * size_t(labels.reward.size()));
            return bytes;
        };
        std::unordered_map<size_t, size_t> seen;
        std::optional<std::pair<size_t, size_t>> twins;
        for (size_t k = 0; k < space.classes().size() && !twins; ++k) {
            const auto bytes = bytesOf(space.classes()[k].canonical);
            const auto [it, fresh] = seen.emplace(std::hash<std::string>{}(bytes), k);
            if (!fresh && bytesOf(space.classes()[it->second].canonical) == bytes)
                twins = std::pair{it->second, k};
        }
        QVERIFY(twins);
        const auto& first = space.classes()[twins->first].canonical;
        const auto& second = space.classes()[twins->second].canonical;
        setup.evaluator->evaluate(first);
        const auto copied = setup.evaluator->evaluate(second);
        QCOMPARE(copied.returnSeconds, 0.0); // nothing was propagated: a copy
        QVERIFY(copied.key == logic::canonicalKey(second));
        const auto alone = search::prepareCtf(ex).evaluator->evaluate(second);
        QCOMPARE(copied.spec, alone.spec);
        QCOMPARE(copied.wkl, alone.wkl);
        QCOMPARE(copied.expectedReturn, alone.expectedReturn);
        QCOMPARE(copied.goalProbability, alone.goalProbability);
        QCOMPARE(copied.entropy, alone.entropy);
        QCOMPARE(copied.sweeps, alone.sweeps);
        QCOMPARE(copied.targetSatisfaction, alone.targetSatisfaction);
        QVERIFY(alone.returnSeconds > 0.0);
    }
};

QTEST_GUILESS_MAIN(TestExactEvaluator)
#include "tst_ctf_evaluator.moc"
