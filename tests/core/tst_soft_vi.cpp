// Soft value iteration and its fixed-point solver on tiny MDPs whose solutions are known.
#include "learn/fixed_point.h"
#include "learn/soft_vi.h"
#include "util/errors.h"

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include <QtTest>

using namespace ltlens;
using namespace ltlens::learn;

namespace {

// One state, two actions, both terminal: action 0 pays 1, action 1 pays 0.
TabularMdp banditMdp()
{
    TabularMdp mdp;
    mdp.stateCount = 1;
    mdp.actionCount = 2;
    mdp.outcomes.resize(2);
    mdp.at(0, 0).push_back({0, 1.0, 1.0, true});
    mdp.at(0, 1).push_back({0, 1.0, 0.0, true});
    return mdp;
}

// A chain 0..n-1. Action 0 steps left (stays at 0), action 1 steps right and, from the last
// state, finishes with reward 1; action 2 cashes in `small` at once. With gamma^(n-1) < small <
// gamma^(n-2) the hard optimum is "cash in" at state 0 and "right" everywhere else.
constexpr int kChain = 8;
constexpr double kChainGamma = 0.9;
constexpr double kSmall = 0.5;

TabularMdp chainMdp()
{
    TabularMdp mdp;
    mdp.stateCount = kChain;
    mdp.actionCount = 3;
    mdp.outcomes.resize(static_cast<size_t>(kChain * 3));
    for (int s = 0; s < kChain; ++s) {
        mdp.at(s, 0).push_back({std::max(0, s - 1), 1.0, 0.0, false});
        if (s == kChain - 1)
            mdp.at(s, 1).push_back({0, 1.0, 1.0, true});
        else
            mdp.at(s, 1).push_back({s + 1, 1.0, 0.0, false});
        mdp.at(s, 2).push_back({0, 1.0, kSmall, true});
    }
    return mdp;
}

// The hard optimum of chainMdp: V*(s) = max(small, gamma^(n-1-s)).
double chainOptimalValue(int s)
{
    return std::max(kSmall, std::pow(kChainGamma, kChain - 1 - s));
}

int chainOptimalAction(int s)
{
    return std::pow(kChainGamma, kChain - 1 - s) > kSmall ? 1 : 2;
}

// A slowly mixing random walk on a ring with random rewards and no terminal states: with gamma
// 0.99 plain iteration needs thousands of sweeps.
TabularMdp ringMdp(std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> reward(-1.0, 1.0);
    std::uniform_real_distribution<double> stick(0.5, 0.9);
    TabularMdp mdp;
    mdp.stateCount = 40;
    mdp.actionCount = 3;
    mdp.outcomes.resize(static_cast<size_t>(mdp.stateCount * mdp.actionCount));
    for (int s = 0; s < mdp.stateCount; ++s)
        for (int a = 0; a < mdp.actionCount; ++a) {
            const int target = (s + a - 1 + mdp.stateCount) % mdp.stateCount; // left, stay, right
            const double p = stick(rng);
            const double r = reward(rng);
            mdp.at(s, a).push_back({target, p, r, false});
            mdp.at(s, a).push_back({s, 1.0 - p, r, false});
        }
    return mdp;
}

// The soft Bellman operator of an MDP, for calling solveFixedPoint directly.
Operator softOperator(const TabularMdp& mdp, double gamma, double tau)
{
    return [&mdp, gamma, tau](const Eigen::VectorXd& v, Eigen::VectorXd& tv) {
        const Eigen::MatrixXd q = qValues(mdp, v, gamma);
        tv.resize(mdp.stateCount);
        for (int s = 0; s < mdp.stateCount; ++s) {
            const Eigen::RowVectorXd row = q.row(s);
            tv(s) = softValue(row.data(), mdp.actionCount, tau);
        }
    };
}

double supNorm(const Eigen::VectorXd& x)
{
    return x.lpNorm<Eigen::Infinity>();
}

} // namespace

class TestSoftVi : public QObject {
    Q_OBJECT
private slots:
    void banditClosedForm_data()
    {
        QTest::addColumn<double>("tau");
        QTest::addColumn<int>("memory");
        QTest::newRow("tau 1") << 1.0 << 5;
        QTest::newRow("tau 0.3") << 0.3 << 5;
        QTest::newRow("tau 0.05") << 0.05 << 5;
        QTest::newRow("tau 0.01 plain") << 0.01 << 0;
    }

    // V = tau log((e^{1/tau} + 1) / 2), pi(0) = e^{1/tau} / (e^{1/tau} + 1).
    void banditClosedForm()
    {
        QFETCH(double, tau);
        QFETCH(int, memory);
        SoftViConfig config;
        config.gamma = 0.9;
        config.temperature = tau;
        config.solver.andersonMemory = memory;
        const auto sol = solveSoftVi(banditMdp(), config);
        const double e = std::exp(1.0 / tau);
        const double v = tau * std::log((e + 1.0) / 2.0);
        QVERIFY2(
            std::abs(sol.values(0) - v) < 1e-9,
            qPrintable(
                QString("V %1 expected %2").arg(sol.values(0), 0, 'g', 17).arg(v, 0, 'g', 17)));
        const double p0 = e / (e + 1.0);
        QVERIFY(std::abs(std::exp(sol.logPolicy(0, 0)) - p0) < 1e-9);
        QVERIFY(std::abs(std::exp(sol.logPolicy(0, 1)) - (1.0 - p0)) < 1e-9);
        QVERIFY(std::abs(sol.logPolicy(0, 1) - (-std::log(e + 1.0))) < 1e-9);
        QVERIFY(sol.stats.converged);
        // softValue on its own gives the same number.
        const double q[2] = {1.0, 0.0};
        QVERIFY(std::abs(softValue(q, 2, tau) - v) < 1e-12);
    }

    // As the temperature goes to 0 the soft solution approaches the hard optimum.
    void chainApproachesHardOptimum()
    {
        const TabularMdp mdp = chainMdp();
        double previousGap = 1e300;
        for (double tau : {1e-1, 1e-2, 1e-4}) {
            SoftViConfig config;
            config.gamma = kChainGamma;
            config.temperature = tau;
            config.solver.tolerance = 1e-13;
            const auto sol = solveSoftVi(mdp, config);
            QVERIFY(sol.stats.converged);
            double gap = 0.0;
            for (int s = 0; s < kChain; ++s) {
                const double vStar = chainOptimalValue(s);
                // KL to uniform: V <= V*, and V >= V* - tau log|A| / (1 - gamma).
                QVERIFY(sol.values(s) <= vStar + 1e-12);
                QVERIFY(sol.values(s) >= vStar - tau * std::log(3.0) / (1.0 - kChainGamma) - 1e-12);
                gap = std::max(gap, vStar - sol.values(s));
                // Each row is a distribution.
                QVERIFY(std::abs(sol.logPolicy.row(s).array().exp().sum() - 1.0) < 1e-12);
            }
            QVERIFY(gap < previousGap);
            previousGap = gap;
            if (tau == 1e-4) {
                QVERIFY(gap < 2e-3);
                for (int s = 0; s < kChain; ++s)
                    QVERIFY2(std::exp(sol.logPolicy(s, chainOptimalAction(s))) > 0.999,
                             qPrintable(QString("state %1").arg(s)));
            }
        }
        // Both regimes of the optimum occur.
        QCOMPARE(chainOptimalAction(0), 2);
        QCOMPARE(chainOptimalAction(1), 1);
    }

    void andersonMatchesPlainIteration()
    {
        const TabularMdp mdp = ringMdp(20240601);
        SoftViConfig config;
        config.gamma = 0.99;
        config.temperature = 0.1;
        config.solver.tolerance = 1e-12;
        config.solver.maxIterations = 100000;
        config.solver.andersonMemory = 0;
        const auto plain = solveSoftVi(mdp, config);
        config.solver.andersonMemory = 5;
        const auto anderson = solveSoftVi(mdp, config);
        QVERIFY(plain.stats.converged);
        QVERIFY(anderson.stats.converged);
        QCOMPARE(plain.stats.restarts, 0);
        QVERIFY(supNorm(plain.values - anderson.values) < 1e-8);
        QVERIFY((plain.logPolicy - anderson.logPolicy).cwiseAbs().maxCoeff() < 1e-7);
        qInfo("plain %d sweeps, anderson %d sweeps (%d restarts)", plain.stats.iterations,
              anderson.stats.iterations, anderson.stats.restarts);
        // Plain iteration contracts by about gamma per sweep: it needs well over a thousand.
        QVERIFY(plain.stats.iterations > 1000);
        QVERIFY(anderson.stats.iterations < plain.stats.iterations / 2);
    }

    void residualAndConvergence_data()
    {
        QTest::addColumn<int>("memory");
        QTest::newRow("plain") << 0;
        QTest::newRow("anderson") << 5;
    }

    void residualAndConvergence()
    {
        QFETCH(int, memory);
        const TabularMdp mdp = ringMdp(7);
        const Operator T = softOperator(mdp, 0.99, 0.1);
        FixedPointConfig config;
        config.tolerance = 1e-9;
        config.andersonMemory = memory;
        Eigen::VectorXd x = Eigen::VectorXd::Zero(mdp.stateCount);
        const auto stats = solveFixedPoint(x, T, config);
        QVERIFY(stats.converged);
        QVERIFY(stats.residual <= config.tolerance);
        QVERIFY(stats.iterations > 1);
        QVERIFY(stats.iterations <= config.maxIterations);
        // The convergence curve has one residual per application of T and ends at the reported one.
        QCOMPARE(static_cast<int>(stats.residuals.size()), stats.iterations);
        QCOMPARE(stats.residuals.back(), stats.residual);
        QVERIFY(stats.residuals.front() > stats.residuals.back());
        // The returned x is an image of T, so its own residual is at most gamma times the
        // reported one.
        Eigen::VectorXd tx;
        T(x, tx);
        const double actual = supNorm(tx - x);
        QVERIFY2(actual <= stats.residual + 1e-15,
                 qPrintable(QString("%1 > %2").arg(actual).arg(stats.residual)));

        // Capped: not converged, the residual is still above the tolerance.
        config.maxIterations = 5;
        x.setZero();
        const auto capped = solveFixedPoint(x, T, config);
        QVERIFY(!capped.converged);
        QVERIFY(capped.residual > config.tolerance);
        QVERIFY(capped.iterations >= 5);
        QVERIFY2(capped.iterations <= config.maxIterations,
                 qPrintable(QString("%1 applications of T").arg(capped.iterations)));
        if (memory == 0)
            QCOMPARE(capped.iterations, 5);
    }

    void plainIterationSolvesLinearSystem()
    {
        // T(x) = b + c A x with a known fixed point x* = (I - cA)^{-1} b.
        Eigen::MatrixXd A(3, 3);
        A << 0.5, 0.3, 0.2, 0.1, 0.8, 0.1, 0.3, 0.3, 0.4;
        Eigen::VectorXd b(3);
        b << 1.0, -2.0, 0.5;
        const double c = 0.95;
        const Operator T = [&](const Eigen::VectorXd& x, Eigen::VectorXd& tx) {
            tx = b + c * (A * x);
        };
        const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(3, 3);
        const Eigen::VectorXd exact = (I - c * A).inverse() * b;
        for (int memory : {0, 1, 5}) {
            FixedPointConfig config;
            config.tolerance = 1e-13;
            config.andersonMemory = memory;
            Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
            const auto stats = solveFixedPoint(x, T, config);
            QVERIFY(stats.converged);
            QVERIFY2(supNorm(x - exact) < 1e-10, qPrintable(QString("memory %1").arg(memory)));
        }
    }

    void stoppedTokenCancels()
    {
        const TabularMdp mdp = ringMdp(3);
        std::stop_source source;
        source.request_stop();
        FixedPointConfig config;
        Eigen::VectorXd x = Eigen::VectorXd::Zero(mdp.stateCount);
        QVERIFY_THROWS_EXCEPTION(Cancelled, solveFixedPoint(x, softOperator(mdp, 0.99, 0.1), config,
                                                            source.get_token()));
        SoftViConfig vi;
        QVERIFY_THROWS_EXCEPTION(Cancelled, solveSoftVi(mdp, vi, source.get_token()));
        // A token that is not stopped changes nothing.
        std::stop_source live;
        x.setZero();
        QVERIFY(
            solveFixedPoint(x, softOperator(mdp, 0.99, 0.1), config, live.get_token()).converged);
    }

    // Two states, two actions, worked out by hand.
    void expectedReturnByHand()
    {
        TabularMdp mdp;
        mdp.stateCount = 2;
        mdp.actionCount = 2;
        mdp.outcomes.resize(4);
        mdp.at(0, 0).push_back({1, 1.0, 1.0, false});  // pay 1, go to state 1
        mdp.at(0, 1).push_back({0, 0.5, 2.0, true});   // half the time finish with 2
        mdp.at(0, 1).push_back({0, 0.5, 0.0, false});  // else stay at 0
        mdp.at(1, 0).push_back({0, 1.0, 3.0, true});   // finish with 3
        mdp.at(1, 1).push_back({1, 1.0, -1.0, false}); // pay -1, stay
        Eigen::MatrixXd logPolicy(2, 2);
        logPolicy << std::log(0.25), std::log(0.75), std::log(0.6), std::log(0.4);
        const std::vector<std::pair<int, double>> start0{{0, 1.0}};
        // Step 1: 0.25 * 1 + 0.375 * 2 = 1; then d = (0.375, 0.25).
        // Step 2: 0.375 (0.25 * 1 + 0.375 * 2) + 0.25 (0.6 * 3 - 0.4) = 0.375 + 0.35 = 0.725.
        QVERIFY(std::abs(expectedReturn(mdp, logPolicy, start0, 0) - 0.0) < 1e-15);
        QVERIFY(std::abs(expectedReturn(mdp, logPolicy, start0, 1) - 1.0) < 1e-12);
        QVERIFY(std::abs(expectedReturn(mdp, logPolicy, start0, 2) - 1.725) < 1e-12);
        // A split initial distribution, one step: 0.5 * 1 + 0.5 * 1.4.
        const std::vector<std::pair<int, double>> split{{0, 0.5}, {1, 0.5}};
        QVERIFY(std::abs(expectedReturn(mdp, logPolicy, split, 1) - 1.2) < 1e-12);
        // Repeated entries add up.
        const std::vector<std::pair<int, double>> repeated{{1, 0.5}, {1, 0.5}};
        QVERIFY(std::abs(expectedReturn(mdp, logPolicy, repeated, 1) - 1.4) < 1e-12);
    }

    void qValuesByHand()
    {
        TabularMdp mdp;
        mdp.stateCount = 2;
        mdp.actionCount = 2;
        mdp.outcomes.resize(4);
        mdp.at(0, 0).push_back({1, 0.5, 1.0, false});
        mdp.at(0, 0).push_back({0, 0.5, 0.0, true});
        mdp.at(0, 1).push_back({0, 1.0, -1.0, false});
        mdp.at(1, 0).push_back({1, 1.0, 0.0, false});
        mdp.at(1, 1).push_back({0, 1.0, 2.0, true});
        const Eigen::Vector2d v(10.0, 20.0);
        const Eigen::MatrixXd q = qValues(mdp, v, 0.5);
        QCOMPARE(q(0, 0), 0.5 * (1.0 + 0.5 * 20.0)); // the terminal half adds nothing
        QCOMPARE(q(0, 1), -1.0 + 0.5 * 10.0);
        QCOMPARE(q(1, 0), 0.5 * 20.0);
        QCOMPARE(q(1, 1), 2.0);
    }
};

QTEST_APPLESS_MAIN(TestSoftVi)
#include "tst_soft_vi.moc"
