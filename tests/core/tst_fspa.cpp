#include "automaton/fspa.h"
#include "automaton/reward.h"
#include "logic/parser.h"
#include "logic/space.h"
#include "util/errors.h"

#include <random>

#include <QtTest>

using namespace ltlens::automaton;
using namespace ltlens::logic;

namespace {

const PredicateSet kNames = PredicateSet::fromNames({"a", "b", "c", "d"});

// F(phi_F) & G(phi_G) on a finite trace by brute force, with the tie rule "holds iff rho > 0"
// applied to each part at each step.
bool bruteForce(const Explanation& e, const std::vector<std::vector<double>>& trace)
{
    bool eventually = false;
    bool globally = true;
    for (const auto& rho : trace) {
        eventually = eventually || holds(partFormula(e, Part::F), rho);
        globally = globally && holds(partFormula(e, Part::G), rho);
    }
    return eventually && globally;
}

} // namespace

class TestFspa : public QObject {
    Q_OBJECT
private slots:
    void structure()
    {
        const Fspa fspa(parseExplanation("F(a & !b) & G(!c | d)", kNames));
        QCOMPARE(fspa.states().size(), size_t(3));
        QCOMPARE(fspa.initial(), Fspa::kPending);
        QVERIFY(fspa.isFinal(Fspa::kGoal));
        QVERIFY(fspa.isTrap(Fspa::kTrap));
        QCOMPARE(fspa.edges().size(), size_t(6));
        QCOMPARE(QString::fromStdString(toAscii(fspa.edges()[0].guard, kNames.names())),
                 QString("(a&!b)&(!c|d)"));
        QCOMPARE(QString::fromStdString(toAscii(fspa.edges()[1].guard, kNames.names())),
                 QString("!(!c|d)"));
    }

    void tieRule()
    {
        // psi = f < c has rho = c - f; at rho = 0 both psi and !psi are false.
        const std::vector<double> zero{0.0};
        QVERIFY(!holds(Formula::atomic(0), zero));
        QVERIFY(!holds(Formula::negation(Formula::atomic(0)), zero));
        const std::vector<double> negZero{-0.0};
        QVERIFY(!holds(Formula::atomic(0), negZero));
        QVERIFY(!holds(Formula::negation(Formula::atomic(0)), negZero));
        // phi_G at robustness 0 does not hold: the automaton traps, with reward 0.
        QCOMPARE(Fspa::stepFromParts(Fspa::kPending, 1.0, 0.0), Fspa::kTrap);
        QCOMPARE(Fspa::stepFromParts(Fspa::kPending, 1.0, -0.0), Fspa::kTrap);
        QCOMPARE(Fspa::stepFromParts(Fspa::kPending, 0.0, 1.0), Fspa::kPending);
        QCOMPARE(Fspa::stepFromParts(Fspa::kPending, 0.5, 1.0), Fspa::kGoal);
        QCOMPARE(transitionReward({}, Fspa::kPending, Fspa::kTrap, 1.0, 0.0), 0.0);
    }

    void rewards()
    {
        RewardConfig sparse;
        QCOMPARE(transitionReward(sparse, Fspa::kPending, Fspa::kGoal, 0.5, 2.0), 0.5);
        QCOMPARE(transitionReward(sparse, Fspa::kPending, Fspa::kGoal, 3.0, 2.0), 2.0);
        QCOMPARE(transitionReward(sparse, Fspa::kPending, Fspa::kTrap, 3.0, -1.5), -1.5);
        QCOMPARE(transitionReward(sparse, Fspa::kPending, Fspa::kPending, -1.0, 2.0), 0.0);
        QCOMPARE(transitionReward(sparse, Fspa::kGoal, Fspa::kGoal, 1.0, 1.0), 0.0);
        RewardConfig dense{RewardConfig::Kind::Dense, 100.0, 0.01};
        QCOMPARE(transitionReward(dense, Fspa::kPending, Fspa::kPending, -1.0, 2.0), -1.0);
        QCOMPARE(transitionReward(dense, Fspa::kPending, Fspa::kGoal, 0.5, 2.0), 50.0);
        // A trap penalty adds to the trap's rho_G only, in reward units before the scale.
        RewardConfig penalised{RewardConfig::Kind::Dense, 2.0, 0.01, 1.0};
        QCOMPARE(transitionReward(penalised, Fspa::kPending, Fspa::kTrap, 3.0, -0.01), -2.02);
        QCOMPARE(transitionReward(penalised, Fspa::kPending, Fspa::kGoal, 0.5, 2.0), 1.0);
        QCOMPARE(transitionReward(penalised, Fspa::kPending, Fspa::kPending, -1.0, 2.0), -0.02);
        QCOMPARE(transitionReward(penalised, Fspa::kTrap, Fspa::kTrap, -1.0, -1.0), 0.0);
        QVERIFY_THROWS_EXCEPTION(ltlens::InputError, rewardKindFromString("shaped"));
    }

    // The FSPA's verdict equals brute force on random traces, for random explanations of the
    // N=4 clause space; the trace robustness has the verdict's sign.
    void verdictMatchesBruteForceOnRandomTraces()
    {
        const SpaceOptions o{4, true, false};
        const ExplanationSpace space(o, kNames.names());
        std::mt19937_64 rng(12345);
        std::uniform_int_distribution<std::uint64_t> pick(0, space.vectorSpace() - 1);
        std::uniform_int_distribution<int> length(1, 8);
        // A coarse grid makes ties (rho = 0) frequent; the continuous values cover the rest.
        const std::vector<double> grid{-1.0, -0.5, 0.0, 0.5, 1.0, 1.0, 1.5, 2.0};
        std::uniform_int_distribution<size_t> gridPick(0, grid.size() - 1);
        std::uniform_real_distribution<double> real(-1.0, 3.0);
        int traces = 0, accepted = 0;
        while (traces < 5000) {
            const Explanation e = space.vectorAt(pick(rng));
            if (!isInSpace(e, o))
                continue;
            const Fspa fspa(e);
            std::vector<std::vector<double>> trace(static_cast<size_t>(length(rng)),
                                                   std::vector<double>(4));
            const bool coarse = traces % 2 == 0;
            for (auto& rho : trace)
                for (auto& v : rho)
                    v = coarse ? grid[gridPick(rng)] : real(rng);
            const bool verdict = acceptsTrace(fspa, trace);
            QCOMPARE(verdict, bruteForce(e, trace));
            const double r = traceRobustness(e, trace);
            QCOMPARE(r > 0.0, verdict);
            // F and G follow the paper's max/min over the trace.
            double maxF = -1e300, minG = 1e300;
            for (const auto& rho : trace) {
                maxF = std::max(maxF, robustness(partFormula(e, Part::F), rho));
                minG = std::min(minG, robustness(partFormula(e, Part::G), rho));
            }
            QCOMPARE(r, std::min(maxF, minG));
            accepted += verdict;
            ++traces;
        }
        // The property is not vacuous: both verdicts occur often.
        qInfo("accepted %d of %d traces", accepted, traces);
        QVERIFY(accepted > 250);
        QVERIFY(accepted < 4750);
    }

    void partRobustnessMatchesFormula()
    {
        const SpaceOptions o{4, true, true};
        const ExplanationSpace space(o, kNames.names());
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> real(-3.0, 3.0);
        for (std::uint64_t i = 0; i < space.vectorSpace(); i += 13) {
            const Explanation e = space.vectorAt(i);
            if (!isInSpace(e, o))
                continue;
            std::vector<double> rho{real(rng), real(rng), real(rng), real(rng)};
            for (Part p : {Part::F, Part::G})
                QCOMPARE(partRobustness(e, p, rho), robustness(partFormula(e, p), rho));
        }
    }
};

QTEST_APPLESS_MAIN(TestFspa)
#include "tst_fspa.moc"
