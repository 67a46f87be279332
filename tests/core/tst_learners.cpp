// The RL learners (PPO, SAC with HER) on small tasks with known answers, their distributions
// against closed forms, GAE against a hand computation, determinism, cancellation and the
// policy files they write.
#include "learn/rl/distributions.h"
#include "learn/rl/gae.h"
#include "learn/rl/gaussian_kl.h"
#include "learn/rl/learner.h"
#include "policy/policy_file.h"
#include "support/toy_tasks.h"
#include "util/errors.h"

#include <cmath>

#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;
using namespace ltlens::learn;
using ltlens::policy::ObservationBatch;

namespace {

ObservationBatch column(std::initializer_list<float> values)
{
    ObservationBatch obs(static_cast<Eigen::Index>(values.size()), 1);
    Eigen::Index i = 0;
    for (float v : values)
        obs(i++, 0) = v;
    return obs;
}

PpoConfig smallPpo()
{
    PpoConfig c;
    c.steps = 24576;
    c.envs = 8;
    c.rolloutSteps = 64;
    c.minibatch = 256;
    c.epochs = 4;
    c.hidden = {32, 32};
    c.learningRate = 3e-3;
    c.entropyCoef = 0.0;
    return c;
}

SacConfig smallSac()
{
    SacConfig c;
    c.steps = 3000;
    c.batch = 128;
    c.learningStarts = 300;
    c.hidden = {64, 64};
    c.learningRate = 3e-3;
    return c;
}

// Mean of tanh(mean action) of a squashed Gaussian policy at the observations.
double meanSquashedAction(const policy::TorchScriptPolicy& p, const ObservationBatch& obs)
{
    return p.gaussian(obs).mean.array().tanh().mean();
}

} // namespace

class TestLearners : public QObject {
    Q_OBJECT

private slots:
    void gaeMatchesHandComputation()
    {
        // Two environments, three steps; environment 0 ends its episode after step 1.
        const double g = 0.9, l = 0.8;
        const std::vector<float> r{1, 0, 0, 2, 1, 0}; // [t][e]
        const std::vector<float> v{0.5f, 1, 0.2f, 1.5f, 0.3f, 0.4f};
        const std::vector<std::uint8_t> done{0, 0, 1, 0, 0, 0};
        const std::vector<float> next{0.7f, 0.6f};
        std::vector<float> adv(6), ret(6);
        computeGae(3, 2, r, v, done, next, g, l, adv, ret);
        // Environment 0: t=2 bootstraps from next, t=1 is cut, t=0 chains into t=1.
        const double d2 = 1 + g * 0.7 - 0.3, a2 = d2;
        const double d1 = 0 - 0.2, a1 = d1;
        const double d0 = 1 + g * 0.2 - 0.5, a0 = d0 + g * l * a1;
        QVERIFY(std::abs(adv[4] - a2) < 1e-6);
        QVERIFY(std::abs(adv[2] - a1) < 1e-6);
        QVERIFY(std::abs(adv[0] - a0) < 1e-6);
        // Environment 1: no cut.
        const double e2 = 0 + g * 0.6 - 0.4, b2 = e2;
        const double e1 = 2 + g * 0.4 - 1.5, b1 = e1 + g * l * b2;
        const double e0 = 0 + g * 1.5 - 1, b0 = e0 + g * l * b1;
        QVERIFY(std::abs(adv[5] - b2) < 1e-6);
        QVERIFY(std::abs(adv[3] - b1) < 1e-6);
        QVERIFY(std::abs(adv[1] - b0) < 1e-6);
        for (int k = 0; k < 6; ++k)
            QVERIFY(std::abs(ret[static_cast<size_t>(k)] -
                             (adv[static_cast<size_t>(k)] + v[static_cast<size_t>(k)])) < 1e-6);
        std::vector<float> shortBuf(5);
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                 computeGae(3, 2, r, v, done, next, g, l, shortBuf, ret));
    }

    void gaussianMatchesClosedForms()
    {
        Eigen::MatrixXd mean(2, 2), logStd(2, 2), x(2, 2);
        mean << 0.0, 1.0, -0.5, 2.0;
        logStd << 0.0, std::log(0.5), std::log(2.0), -1.0;
        x << 0.3, 0.2, 1.0, 2.5;
        const auto lp = gaussianLogProb(mean, logStd, x);
        const auto h = gaussianEntropy(logStd);
        for (int i = 0; i < 2; ++i) {
            double expectLp = 0.0, expectH = 0.0;
            for (int j = 0; j < 2; ++j) {
                const double s = std::exp(logStd(i, j));
                const double z = (x(i, j) - mean(i, j)) / s;
                expectLp += -0.5 * z * z - std::log(s * std::sqrt(2.0 * M_PI));
                expectH += 0.5 * std::log(2.0 * M_PI * M_E * s * s);
            }
            QVERIFY2(std::abs(lp(i) - expectLp) < 1e-12,
                     qPrintable(QString::number(lp(i) - expectLp)));
            QVERIFY(std::abs(h(i) - expectH) < 1e-12);
        }
    }

    void squashedGaussianIsADensityOnTheBox()
    {
        // Change of variables: log p(a) = log N(u) - log(1 - tanh(u)^2), including |u| where
        // the naive formula loses every digit; and it integrates to 1 over a in (-1, 1).
        Eigen::MatrixXd mean(1, 1), logStd(1, 1), u(1, 1);
        mean << 0.4;
        logStd << std::log(0.7);
        for (double uv : {-2.0, 0.0, 0.5, 3.0}) {
            u << uv;
            const double expect =
                gaussianLogProb(mean, logStd, u)(0) - std::log(1.0 - std::tanh(uv) * std::tanh(uv));
            QVERIFY(std::abs(squashedGaussianLogProb(mean, logStd, u)(0) - expect) < 1e-9);
        }
        u << 30.0;
        QVERIFY(std::isfinite(squashedGaussianLogProb(mean, logStd, u)(0)));
        double integral = 0.0;
        const int n = 20000;
        for (int k = 0; k < n; ++k) {
            const double a = -1.0 + (k + 0.5) * 2.0 / n;
            u << std::atanh(a);
            integral += std::exp(squashedGaussianLogProb(mean, logStd, u)(0)) * 2.0 / n;
        }
        QVERIFY2(std::abs(integral - 1.0) < 1e-3, qPrintable(QString::number(integral)));
    }

    // The KL of clipped Gaussians against a numerical integral (two atoms plus the interior),
    // its limits inside the bounds and for saturated actions.
    void clippedGaussianKlMatchesIntegral()
    {
        using V = std::vector<double>;
        auto pdf = [](double x, double m, double sd) {
            return std::exp(-0.5 * (x - m) * (x - m) / (sd * sd)) / (sd * std::sqrt(2 * M_PI));
        };
        auto cdf = [](double x, double m, double sd) {
            return 0.5 * std::erfc(-(x - m) / (sd * std::sqrt(2.0)));
        };
        auto upper = [](double x, double m, double sd) {
            return 0.5 * std::erfc((x - m) / (sd * std::sqrt(2.0)));
        };
        auto numeric = [&](double mp, double sp, double mq, double sq) {
            const double lowP = cdf(-1, mp, sp), lowQ = cdf(-1, mq, sq);
            const double highP = upper(1, mp, sp), highQ = upper(1, mq, sq);
            double kl = 0.0;
            if (lowP > 0)
                kl += lowP * std::log(lowP / lowQ);
            if (highP > 0)
                kl += highP * std::log(highP / highQ);
            const int n = 200000;
            const double h = 2.0 / n;
            for (int i = 0; i < n; ++i) {
                const double x = -1.0 + (i + 0.5) * h;
                const double p = pdf(x, mp, sp);
                kl += p * std::log(p / pdf(x, mq, sq)) * h;
            }
            return kl;
        };
        const double cases[][4] = {{0.4, 0.7, -0.2, 1.3},
                                   {1.5, 0.5, 0.3, 0.8},
                                   {-0.9, 0.2, -1.2, 0.4},
                                   {0.0, 2.0, 0.5, 1.0}};
        for (const auto& c : cases) {
            const double closed = clippedGaussianKlPerDimension(V{c[0]}, V{std::log(c[1])}, V{c[2]},
                                                                V{std::log(c[3])});
            const double integral = numeric(c[0], c[1], c[2], c[3]);
            QVERIFY2(std::abs(closed - integral) < 1e-6 * std::max(1.0, integral),
                     qPrintable(QString("%1 vs %2").arg(closed).arg(integral)));
        }
        // Far inside the bounds: the plain Gaussian KL.
        const double inside =
            clippedGaussianKlPerDimension(V{0.05}, V{std::log(0.05)}, V{-0.02}, V{std::log(0.07)});
        const double plain =
            gaussianKlPerDimension(V{0.05}, V{std::log(0.05)}, V{-0.02}, V{std::log(0.07)});
        QVERIFY(std::abs(inside - plain) < 1e-9 * plain);
        // Both saturated at +1: the executed actions agree, though the Gaussians do not.
        const double saturated =
            clippedGaussianKlPerDimension(V{3.0}, V{std::log(0.1)}, V{6.0}, V{std::log(0.5)});
        QVERIFY(saturated < 1e-12);
        QVERIFY(gaussianKlPerDimension(V{3.0}, V{std::log(0.1)}, V{6.0}, V{std::log(0.5)}) > 10.0);
        // Identical: 0; one saturated and one not: large but finite.
        QCOMPARE(clippedGaussianKlPerDimension(V{0.3}, V{-1.0}, V{0.3}, V{-1.0}), 0.0);
        const double apart =
            clippedGaussianKlPerDimension(V{-4.0}, V{std::log(0.1)}, V{4.0}, V{std::log(0.1)});
        QVERIFY(std::isfinite(apart) && apart > 100.0);
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, clippedGaussianKlPerDimension(
                                                            V{0.0}, V{0.0}, V{0.0}, V{0.0}, 1, 1));
    }

    void gaussianKlMatchesIntegralAndIdentities()
    {
        using V = std::vector<double>;
        // Identical distributions: 0. Equal stds: the squared mean gap over 2 s^2.
        QCOMPARE(gaussianKlPerDimension(V{0.3, -1}, V{0.1, -2}, V{0.3, -1}, V{0.1, -2}), 0.0);
        const double s = 0.5;
        const double kl = gaussianKlPerDimension(V{1.0}, V{std::log(s)}, V{0.0}, V{std::log(s)});
        QVERIFY(std::abs(kl - 1.0 / (2 * s * s)) < 1e-12);
        // One dimension against a numerical integral of p log(p / q).
        const double mp = 0.4, sp = 0.7, mq = -0.2, sq = 1.3;
        auto pdf = [](double x, double m, double sd) {
            return std::exp(-0.5 * (x - m) * (x - m) / (sd * sd)) / (sd * std::sqrt(2 * M_PI));
        };
        double integral = 0.0;
        const double h = 1e-3;
        for (double x = -12.0; x < 12.0; x += h) {
            const double p = pdf(x, mp, sp);
            integral += p * std::log(p / pdf(x, mq, sq)) * h;
        }
        const double closed =
            gaussianKlPerDimension(V{mp}, V{std::log(sp)}, V{mq}, V{std::log(sq)});
        QVERIFY2(std::abs(closed - integral) < 1e-6,
                 qPrintable(QString::number(closed - integral)));
        // Two dimensions: the mean of the per-dimension values; not symmetric.
        const double other = gaussianKlPerDimension(V{0.0}, V{0.0}, V{1.0}, V{0.5});
        const double two = gaussianKlPerDimension(V{mp, 0.0}, V{std::log(sp), 0.0}, V{mq, 1.0},
                                                  V{std::log(sq), 0.5});
        QVERIFY(std::abs(two - 0.5 * (closed + other)) < 1e-12);
        QVERIFY(std::abs(gaussianKlPerDimension(V{mq}, V{std::log(sq)}, V{mp}, V{std::log(sp)}) -
                         closed) > 1e-3);
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument,
                                 gaussianKlPerDimension(V{0.0}, V{0.0, 1.0}, V{0.0}, V{0.0}));
    }

    void categoricalEntropyMatchesDefinition()
    {
        Eigen::MatrixXd logits(2, 3);
        logits << 0.0, 0.0, 0.0, 2.0, -1.0, 0.5;
        const auto h = categoricalEntropy(logits);
        QVERIFY(std::abs(h(0) - std::log(3.0)) < 1e-12);
        const Eigen::ArrayXd p = logits.row(1).array().exp() / logits.row(1).array().exp().sum();
        QVERIFY(std::abs(h(1) + (p * p.log()).sum()) < 1e-12);
    }

    void ppoLearnsTheChain()
    {
        const testing::ChainTask task;
        const auto trained = makePpoLearner(smallPpo(), 0.95)->train(task, 3);
        QVERIFY(trained.network);
        QVERIFY(trained.table.size() == 0);
        const auto lp = trained.network->logProbabilities(column({0.0f, 0.2f, 0.4f, 0.6f, 0.8f}));
        for (int s = 0; s < 5; ++s)
            QVERIFY2(std::exp(lp(s, 1)) > 0.9,
                     qPrintable(QString("P(right | cell %1) = %2").arg(s).arg(std::exp(lp(s, 1)))));
        const auto& curve = trained.stats.curve;
        QVERIFY(curve.size() >= 2);
        QVERIFY(curve.back().meanEpisodeLength < 8.0); // 5 steps is optimal
        QVERIFY(curve.back().meanEpisodeReturn > 0.99);
        QCOMPARE(trained.stats.envSteps, smallPpo().steps);
        QVERIFY(trained.stats.updateSeconds > 0.0 && trained.stats.envSeconds > 0.0);
    }

    // With a task's input features the network learns on them, and the policy (in memory and
    // in its file) still takes the task's observation and computes the same features itself.
    void ppoTrainsOnATasksInputFeatures()
    {
        const testing::ChainTask task;
        const auto features = task.inputFeatures("onehot");
        QVERIFY(features);
        const auto obs = column({0.0f, 0.2f, 0.4f, 0.6f, 0.8f, 1.0f});
        const Eigen::MatrixXd f = computeInputFeatures(*features, obs.cast<double>());
        QCOMPARE(f.rows(), Eigen::Index(6));
        QCOMPARE(f.cols(), Eigen::Index(features->dim));
        QCOMPARE(f, Eigen::MatrixXd(Eigen::MatrixXd::Identity(6, 6)));

        PpoConfig c = smallPpo();
        c.features = "onehot";
        c.normalizeObservations = true;
        const auto trained = makePpoLearner(c, 0.95)->train(task, 3);
        QCOMPARE(trained.network->info().obsDim, 1);
        QCOMPARE(trained.network->info().features, std::string("onehot"));
        const auto lp = trained.network->logProbabilities(obs);
        for (int s = 0; s < 5; ++s)
            QVERIFY2(std::exp(lp(s, 1)) > 0.9,
                     qPrintable(QString("P(right | cell %1) = %2").arg(s).arg(std::exp(lp(s, 1)))));
        QTemporaryDir dir;
        const QString file = dir.filePath("chain.pt");
        trained.network->save(file.toStdString(), policy::TorchScriptPolicy::Format::TorchScript);
        const auto loaded = policy::TorchScriptPolicy::load(file.toStdString());
        QCOMPARE(loaded.info().obsDim, 1);
        QCOMPARE(loaded.info().features, std::string("onehot"));
        QCOMPARE(loaded.logProbabilities(obs), lp);

        // Features the task does not define are refused by name before any training.
        c.features = "cells";
        try {
            makePpoLearner(c, 0.95)->train(task, 3);
            QFAIL("unknown input features were accepted");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()),
                     QString("learner.ppo.features: 'cells' is not defined for the environment "
                             "'chain'"));
        }
        QVERIFY(!task.inputFeatures("cells"));
    }

    void ppoGaussianLearnsToReach()
    {
        const testing::ReachTask task;
        PpoConfig c = smallPpo();
        c.steps = 32768;
        c.learningRate = 1e-3;
        const auto trained = makePpoLearner(c, 0.99)->train(task, 5);
        QVERIFY(trained.network->info().actionKind == policy::ActionKind::Gaussian);
        QVERIFY(!trained.network->info().squash);
        const auto g = trained.network->gaussian(column({-0.2f, 0.0f, 0.2f}));
        for (int i = 0; i < 3; ++i)
            QVERIFY2(g.mean(i, 0) > 0.3, qPrintable(QString("mean action %1").arg(g.mean(i, 0))));
        QVERIFY(trained.stats.curve.back().meanEpisodeReturn > 0.9);
    }

    void ppoIsDeterministicForASeed()
    {
        const testing::ChainTask task;
        PpoConfig c = smallPpo();
        c.steps = 2048;
        const auto learner = makePpoLearner(c, 0.95);
        const auto obs = column({0.0f, 0.4f, 0.8f});
        const auto a = learner->train(task, 11).network->logProbabilities(obs);
        const auto b = learner->train(task, 11).network->logProbabilities(obs);
        const auto other = learner->train(task, 12).network->logProbabilities(obs);
        QCOMPARE(a, b);
        QVERIFY(a != other);
    }

    // Racing continues trainings: in pieces or in one call, the same policy.
    void sessionsContinueWhereTheyStopped()
    {
        const testing::ChainTask chain;
        PpoConfig c = smallPpo();
        c.steps = 2048; // 4 rollouts of 8 x 64
        const auto ppo = makePpoLearner(c, 0.95);
        QCOMPARE(ppo->configuredSteps(), std::int64_t(2048));
        const auto obs = column({0.0f, 0.4f, 0.8f});
        const auto whole = ppo->train(chain, 11);
        auto session = ppo->start(chain, 11);
        QCOMPARE(session->stepsDone(), std::int64_t(0));
        session->trainTo(600); // whole rollouts: 1024
        QCOMPARE(session->stepsDone(), std::int64_t(1024));
        const auto half = session->policy();
        QCOMPARE(half.stats.envSteps, std::int64_t(1024));
        session->trainTo(1024); // nothing left to do
        QCOMPARE(session->stepsDone(), std::int64_t(1024));
        session->trainTo(2048);
        const auto pieces = session->policy();
        QCOMPARE(pieces.network->logProbabilities(obs), whole.network->logProbabilities(obs));
        QVERIFY(half.network->logProbabilities(obs) != whole.network->logProbabilities(obs));
        QCOMPARE(pieces.stats.updates, whole.stats.updates);
        QCOMPARE(pieces.stats.curve.size(), whole.stats.curve.size());

        const testing::ReachTask reach;
        SacConfig s = smallSac();
        s.steps = 1200;
        const auto sac = makeSacLearner(s, 0.95);
        ObservationBatch at(3, 1);
        at << -0.5f, 0.0f, 0.5f;
        const auto sacWhole = sac->train(reach, 4);
        auto sacSession = sac->start(reach, 4);
        sacSession->trainTo(250); // before learning starts
        sacSession->trainTo(777);
        QCOMPARE(sacSession->stepsDone(), std::int64_t(777));
        sacSession->trainTo(1200);
        QCOMPARE(sacSession->policy().network->gaussian(at).mean,
                 sacWhole.network->gaussian(at).mean);
        QCOMPARE(sacSession->policy().stats.curve.size(), sacWhole.stats.curve.size());

        // Exact soft VI solves in one piece.
        QVERIFY_THROWS_EXCEPTION(InputError, makeSoftViLearner({})->start(chain, 1));
    }

    void cancellationStopsTraining()
    {
        const testing::ChainTask task;
        PpoConfig c = smallPpo();
        c.steps = 10'000'000;
        std::stop_source stop;
        int reports = 0;
        const auto progress = [&](const TrainProgress&) {
            if (++reports == 2)
                stop.request_stop();
        };
        QVERIFY_THROWS_EXCEPTION(
            Cancelled, makePpoLearner(c, 0.95)->train(task, 1, stop.get_token(), progress));
        QCOMPARE(reports, 2); // stopped within the next rollout

        SacConfig s = smallSac();
        s.steps = 100'000; // reports every 1,000 steps
        std::stop_source sacStop;
        int sacReports = 0;
        const auto sacProgress = [&](const TrainProgress&) {
            if (++sacReports == 1)
                sacStop.request_stop();
        };
        const testing::ReachTask reach;
        QVERIFY_THROWS_EXCEPTION(
            Cancelled, makeSacLearner(s, 0.95)->train(reach, 1, sacStop.get_token(), sacProgress));
        QCOMPARE(sacReports, 1);
    }

    void trainedPoliciesRoundTripThroughFiles()
    {
        QTemporaryDir dir;
        const testing::ChainTask chain;
        PpoConfig c = smallPpo();
        c.steps = 1024;
        c.normalizeObservations = true;
        const auto discrete = makePpoLearner(c, 0.95)->train(chain, 2).network;
        const QString file = dir.filePath("chain.pt");
        const auto ts = policy::TorchScriptPolicy::Format::TorchScript;
        discrete->save(file.toStdString(), "F(a) & G(b)", ts);
        const auto loaded = policy::TorchScriptPolicy::load(file.toStdString());
        QCOMPARE(loaded.info().env, std::string("chain"));
        QCOMPARE(loaded.info().obsDim, 1);
        QCOMPARE(loaded.info().actionDim, 3);
        QCOMPARE(loaded.info().learner, std::string("ppo"));
        QCOMPARE(*loaded.info().spec, std::string("F(a) & G(b)"));
        QVERIFY(!discrete->info().spec); // the policy in memory is unchanged
        const auto obs = column({0.0f, 0.2f, 1.0f, 3.0f});
        QCOMPARE(loaded.logProbabilities(obs), discrete->logProbabilities(obs));

        const testing::ReachTask reach;
        SacConfig s = smallSac();
        s.steps = 400;
        const auto gaussian = makeSacLearner(s, 0.95)->train(reach, 2).network;
        const QString gfile = dir.filePath("reach.pt");
        gaussian->save(gfile.toStdString(), ts);
        const auto gloaded = policy::TorchScriptPolicy::load(gfile.toStdString());
        QVERIFY(gloaded.info().squash);
        QVERIFY(gloaded.info().actionKind == policy::ActionKind::Gaussian);
        const auto a = gaussian->gaussian(obs), b = gloaded.gaussian(obs);
        QCOMPARE(a.mean, b.mean);
        QCOMPARE(a.logStd, b.logStd);
        QVERIFY_THROWS_EXCEPTION(InputError, gloaded.logProbabilities(obs));
        QVERIFY_THROWS_EXCEPTION(InputError, loaded.gaussian(obs));

        // The weights-only format computes the same MLP in float32, as LibTorch does.
        const QString wfile = dir.filePath("chain.ltp"), wgfile = dir.filePath("reach.ltp");
        discrete->save(wfile.toStdString(), "F(a) & G(b)");
        gaussian->save(wgfile.toStdString());
        const auto wloaded = policy::TorchScriptPolicy::load(wfile.toStdString());
        const auto wgloaded = policy::TorchScriptPolicy::load(wgfile.toStdString());
        QVERIFY(wloaded.isWeightsOnly() && wgloaded.isWeightsOnly());
        QCOMPARE(*wloaded.info().spec, std::string("F(a) & G(b)"));
        QCOMPARE(wloaded.info().learner, std::string("ppo"));
        QVERIFY(wgloaded.info().squash);
        QVERIFY((wloaded.logProbabilities(obs) - discrete->logProbabilities(obs))
                    .cwiseAbs()
                    .maxCoeff() < 1e-5);
        const auto w = wgloaded.gaussian(obs);
        QVERIFY((w.mean - a.mean).cwiseAbs().maxCoeff() < 1e-5);
        QVERIFY((w.logStd - a.logStd).cwiseAbs().maxCoeff() < 1e-5);
    }

    void sacLearnsToReach()
    {
        const testing::ReachTask task;
        const auto trained = makeSacLearner(smallSac(), 0.95)->train(task, 4);
        const double a = meanSquashedAction(*trained.network, column({-0.2f, 0.0f, 0.2f}));
        QVERIFY2(a > 0.5, qPrintable(QString("mean squashed action %1").arg(a)));
        QVERIFY(trained.stats.curve.back().meanEpisodeReturn > 0.9);
        QVERIFY(trained.stats.curve.back().extra > 0.0); // alpha stays positive
    }

    void sacWithHerReachesGoals()
    {
        const testing::GoalReachTask task;
        SacConfig c = smallSac();
        c.her = true;
        c.steps = 4000;
        const auto trained = makeSacLearner(c, 0.95)->train(task, 6);
        // The deterministic actor (tanh of the mean) drives to goals on either side.
        ObservationBatch obs(4, 2);
        obs << 0.0f, 0.7f, 0.0f, -0.7f, 0.5f, -0.5f, -0.6f, 0.3f;
        const auto g = trained.network->gaussian(obs);
        for (int i = 0; i < 4; ++i) {
            const double toward = (obs(i, 1) - obs(i, 0)) * std::tanh(g.mean(i, 0));
            QVERIFY2(toward > 0.0 && std::abs(std::tanh(g.mean(i, 0))) > 0.3,
                     qPrintable(QString("obs %1 %2: action %3")
                                    .arg(obs(i, 0))
                                    .arg(obs(i, 1))
                                    .arg(std::tanh(g.mean(i, 0)))));
        }
        QVERIFY(trained.stats.curve.back().meanEpisodeReturn > -6.0);
        c.her = true;
        const testing::ReachTask plain;
        QVERIFY_THROWS_EXCEPTION(InputError, makeSacLearner(c, 0.95)->train(plain, 1));
        QVERIFY_THROWS_EXCEPTION(InputError,
                                 makeSacLearner(c, 0.95)->train(testing::ChainTask(), 1));
    }

    void badSettingsAreRefused()
    {
        PpoConfig c;
        c.envs = 0;
        QVERIFY_THROWS_EXCEPTION(InputError, makePpoLearner(c, 0.9));
        SacConfig s;
        s.batch = 0;
        QVERIFY_THROWS_EXCEPTION(InputError, makeSacLearner(s, 0.9));
    }
};

QTEST_MAIN(TestLearners)
#include "tst_learners.moc"
