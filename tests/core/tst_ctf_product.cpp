// The factored capture-the-flag product against the generic tabular algorithms and hand-worked
// labels.
#include "automaton/reward.h"
#include "env/ctf/ctf_model.h"
#include "env/ctf/ctf_product.h"
#include "env/ctf/ctf_task.h"
#include "experiment/experiment.h"
#include "learn/rl/distributions.h"
#include "learn/soft_vi.h"
#include "logic/parser.h"
#include "logic/space.h"
#include "util/errors.h"

#include <array>
#include <cmath>
#include <memory>
#include <random>

#include <QtTest>

using namespace ltlens;
using namespace ltlens::env::ctf;
using namespace ltlens::learn;

namespace {

const char* const kPaperBoard = LTLENS_SOURCE_DIR "/resources/maps/ctf_board_0002_obj.txt";
const char* const kTinyMap = LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt";
const char* const kPaperExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";
const char* const kTargetSpec = "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)";

// psi_ba_ra, psi_ba_rf, psi_ba_bt, psi_ra_bf (the order of ctf_paper.json).
const logic::PredicateSet& paperPredicates()
{
    static const logic::PredicateSet set = loadExperiment(kPaperExperiment).predicates;
    return set;
}

const CtfModel& paperModel()
{
    static const CtfModel model(Map::load(kPaperBoard), Rules{});
    return model;
}

const CtfModel& tinyModel()
{
    static const CtfModel model(Map::load(kTinyMap), Rules{});
    return model;
}

int stateAt(const CtfModel& model, Cell blue, Cell red, bool alive = true)
{
    const int b = model.map().cellIndex(blue);
    const int r = model.map().cellIndex(red);
    Q_ASSERT(b >= 0 && r >= 0);
    return model.stateIndex(State{b, r, alive});
}

double featureOf(const CtfModel& model, int s, const char* name)
{
    return model.feature(s, *model.featureIndex(name));
}

// The target spec's part robustness, written out by hand from the features:
//   rho_F = min(1 - d_ba_rf, -(1 - d_ra_bf)),  rho_G = max(-(1.5 - d_ba_ra), 1 - d_ba_bt).
std::pair<double, double> targetParts(const CtfModel& model, int s)
{
    const double rhoF =
        std::min(1.0 - featureOf(model, s, "d_ba_rf"), -(1.0 - featureOf(model, s, "d_ra_bf")));
    const double rhoG =
        std::max(-(1.5 - featureOf(model, s, "d_ba_ra")), 1.0 - featureOf(model, s, "d_ba_bt"));
    return {rhoF, rhoG};
}

logic::Explanation spec(const char* text)
{
    return logic::parseExplanation(text, paperPredicates());
}

const std::vector<const char*> kSpecs = {
    kTargetSpec,
    "F(psi_ra_bf) & G(!psi_ba_rf)",
    "F(psi_ba_ra | psi_ba_bt) & G(!psi_ra_bf & !psi_ba_rf)",
};

double maxAbs(const Eigen::MatrixXd& m)
{
    return m.cwiseAbs().maxCoeff();
}

} // namespace

class TestCtfProduct : public QObject {
    Q_OBJECT
private slots:
    void unknownFeatureIsNamed()
    {
        std::vector<logic::Predicate> ps = paperPredicates().all();
        ps.push_back({"psi_zz", "d_zz", 1.0, ""});
        const logic::PredicateSet set(ps);
        try {
            const CtfProduct product(paperModel(), set);
            QFAIL("no InputError");
        } catch (const InputError& e) {
            const QString what = e.what();
            QVERIFY2(what.contains("'psi_zz'"), qPrintable(what));
            QVERIFY2(what.contains("'d_zz'"), qPrintable(what));
            QVERIFY2(what.contains("d_ba_ra"), qPrintable(what)); // lists the known features
        }
    }

    void robustnessIsThresholdMinusFeature()
    {
        const CtfModel& model = paperModel();
        const CtfProduct product(model, paperPredicates());
        QCOMPARE(product.predicateCount(), 4);
        QCOMPARE(product.stateCount(), model.stateCount());
        QCOMPARE(product.cellCount(), 96);
        std::mt19937_64 rng(99);
        std::uniform_int_distribution<int> pick(0, model.stateCount() - 1);
        std::vector<int> states{stateAt(model, {6, 1}, {4, 9}), stateAt(model, {0, 0}, {0, 1}),
                                stateAt(model, {4, 3}, {9, 0}, false)};
        for (int k = 0; k < 50; ++k)
            states.push_back(pick(rng));
        for (int s : states)
            for (int i = 0; i < 4; ++i) {
                const auto& p = paperPredicates()[i];
                QCOMPARE(product.robustness(s, i),
                         p.threshold - featureOf(model, s, p.feature.c_str()));
                QCOMPARE(product.robustnessRow(s)[i], product.robustness(s, i));
            }
        // By hand: blue on the red flag (6,1), red on the blue flag (4,9).
        const int onFlags = states[0];
        QCOMPARE(product.robustness(onFlags, 1), 1.0);
        QCOMPARE(product.robustness(onFlags, 3), 1.0);
        QCOMPARE(product.robustness(onFlags, 0), 1.5 - std::hypot(2.0, 8.0));
        QCOMPARE(product.robustness(onFlags, 2), 1.0 - 4.0); // (6,5) is the nearest blue cell
        // Blue next to red: d_ba_ra = 1.
        QCOMPARE(product.robustness(states[1], 0), 0.5);
        // Blue at (4,3): the nearest blue-territory cell is (3,5), not behind the obstacle.
        QCOMPARE(product.robustness(states[2], 2), 1.0 - std::sqrt(5.0));
        // Red dead: d_ba_ra = 100.
        QCOMPARE(product.robustness(states[2], 0), 1.5 - 100.0);
    }

    void greaterPredicatesMirrorTheRobustness()
    {
        std::vector<logic::Predicate> flipped = paperPredicates().all();
        for (auto& p : flipped)
            p.comparison = logic::Comparison::Greater;
        const CtfProduct less(paperModel(), paperPredicates());
        const CtfProduct greater(paperModel(), logic::PredicateSet(flipped));
        // IEEE subtraction is exactly antisymmetric, so the comparison is exact.
        for (int s = 0; s < less.stateCount(); ++s)
            for (int i = 0; i < 4; ++i)
                QCOMPARE(greater.robustness(s, i), -less.robustness(s, i));
    }

    void labelsOfTheTargetSpec()
    {
        const CtfModel& model = paperModel();
        const CtfProduct product(model, paperPredicates());
        const automaton::RewardConfig sparse;
        const ArrivalLabels labels = product.label(spec(kTargetSpec), sparse);
        QCOMPARE(int(labels.arrival.size()), model.stateCount());
        QCOMPARE(int(labels.reward.size()), model.stateCount());

        // Blue on the red flag, red far away in its territory: goal, reward min(rho_F, rho_G).
        const int goal = stateAt(model, {6, 1}, {0, 4});
        const auto [gF, gG] = targetParts(model, goal);
        QCOMPARE(gF, 1.0);
        QVERIFY(gG > 0.0);
        QVERIFY(labels.arrival[size_t(goal)] == Arrival::Goal);
        QCOMPARE(labels.reward(goal), std::min(gF, gG));
        // Same with red dead.
        const int goalDead = stateAt(model, {6, 1}, {0, 4}, false);
        QVERIFY(labels.arrival[size_t(goalDead)] == Arrival::Goal);
        QCOMPARE(labels.reward(goalDead), 1.0);

        // Blue next to red in red territory: trap, reward rho_G = 0.5 - 1... < 0.
        const int trap = stateAt(model, {2, 2}, {2, 3});
        const auto [tF, tG] = targetParts(model, trap);
        QCOMPARE(tG, std::max(-(1.5 - 1.0), 1.0 - 3.0));
        QVERIFY(tG < 0.0);
        QVERIFY(labels.arrival[size_t(trap)] == Arrival::Trap);
        QCOMPARE(labels.reward(trap), tG);
        // The same pair in blue territory is fine (psi_ba_bt holds).
        const int safe = stateAt(model, {2, 6}, {2, 7});
        QVERIFY(labels.arrival[size_t(safe)] == Arrival::Continue);
        QCOMPARE(labels.reward(safe), 0.0);
        // Blue on the red flag with red adjacent: trap wins over goal.
        const int flagButCaught = stateAt(model, {6, 1}, {6, 2});
        QVERIFY(labels.arrival[size_t(flagButCaught)] == Arrival::Trap);

        // Every state agrees with the hand-written rule; all three kinds occur.
        int counts[3] = {0, 0, 0};
        for (int s = 0; s < model.stateCount(); ++s) {
            const auto [rhoF, rhoG] = targetParts(model, s);
            Arrival expected = Arrival::Continue;
            double reward = 0.0;
            if (rhoG <= 0.0) {
                expected = Arrival::Trap;
                reward = rhoG;
            } else if (rhoF > 0.0) {
                expected = Arrival::Goal;
                reward = std::min(rhoF, rhoG);
            }
            QVERIFY2(labels.arrival[size_t(s)] == expected, qPrintable(QString("state %1").arg(s)));
            QCOMPARE(labels.reward(s), reward);
            ++counts[int(expected)];
        }
        QVERIFY(counts[0] > 0 && counts[1] > 0 && counts[2] > 0);

        // The reward scale multiplies every reward.
        automaton::RewardConfig scaled;
        scaled.scale = 100.0;
        const ArrivalLabels big = product.label(spec(kTargetSpec), scaled);
        QVERIFY(big.arrival == labels.arrival);
        QVERIFY(maxAbs(big.reward - 100.0 * labels.reward) < 1e-9);
    }

    // THE key cross-check: one factored backup equals the generic backup of the explicit MDP.
    // learner.ppo.features = "cells": every state's observation becomes the one-hot cells of
    // blue and red (row-major over the whole map), red alive, and red's offset from blue.
    void cellsFeaturesAreTheCellsAndTheOffset()
    {
        const CtfModel& model = tinyModel();
        const auto product = std::make_shared<const CtfProduct>(model, paperPredicates());
        const CtfTask task(product, product->label(spec(kTargetSpec), automaton::RewardConfig{}));
        QVERIFY(!task.inputFeatures("observation"));
        const auto features = task.inputFeatures("cells");
        QVERIFY(features);
        const Map& map = model.map();
        const int cells = map.rows() * map.cols();
        QCOMPARE(features->dim, 2 * cells + 6);
        Eigen::MatrixXd obs(model.stateCount(), kObservationSize);
        std::array<float, kObservationSize> o{};
        for (int s = 0; s < model.stateCount(); ++s) {
            encodeObservation(model, model.state(s), o);
            for (int j = 0; j < kObservationSize; ++j)
                obs(s, j) = o[static_cast<size_t>(j)];
        }
        const Eigen::MatrixXd f = computeInputFeatures(*features, obs);
        QCOMPARE(f.rows(), Eigen::Index(model.stateCount()));
        QCOMPARE(f.cols(), Eigen::Index(features->dim));
        const double rowScale = map.rows() - 1, colScale = map.cols() - 1;
        for (int s = 0; s < model.stateCount(); ++s) {
            const State st = model.state(s);
            const Cell b = map.freeCells()[static_cast<size_t>(st.blue)];
            const Cell r = map.freeCells()[static_cast<size_t>(st.red)];
            Eigen::VectorXd expected = Eigen::VectorXd::Zero(features->dim);
            expected(b.row * map.cols() + b.col) = 1.0;
            expected(cells + r.row * map.cols() + r.col) = 1.0;
            expected(2 * cells) = st.redAlive ? 1.0 : 0.0;
            const double dr = r.row - b.row, dc = r.col - b.col;
            expected.tail(5) << dr / rowScale, dc / colScale, std::abs(dr) / rowScale,
                std::abs(dc) / colScale, (std::abs(dr) + std::abs(dc)) / (rowScale + colScale);
            const double error = (f.row(s).transpose() - expected).cwiseAbs().maxCoeff();
            QVERIFY2(error < 1e-6, qPrintable(QString("state %1: error %2").arg(s).arg(error)));
        }
    }

    void factoredBackupMatchesTabular()
    {
        const CtfModel& model = paperModel();
        const CtfProduct product(model, paperPredicates());
        std::mt19937_64 rng(4242);
        std::uniform_real_distribution<double> value(-1.0, 1.0);
        automaton::RewardConfig dense;
        dense.kind = automaton::RewardConfig::Kind::Dense;
        int specIndex = 0;
        for (const char* text : kSpecs) {
            for (const auto& reward : {automaton::RewardConfig{}, dense}) {
                const ArrivalLabels labels = product.label(spec(text), reward);
                const TabularMdp mdp = product.toTabular(labels);
                QCOMPARE(mdp.stateCount, model.stateCount());
                QCOMPARE(mdp.actionCount, kActionCount);
                Eigen::VectorXd v(model.stateCount());
                for (Eigen::Index s = 0; s < v.size(); ++s)
                    v(s) = value(rng);
                for (double gamma : {0.99, 0.5}) {
                    Eigen::MatrixXd fast;
                    product.qValues(labels, gamma, v, fast);
                    const Eigen::MatrixXd slow = qValues(mdp, v, gamma);
                    QCOMPARE(fast.rows(), slow.rows());
                    QCOMPARE(fast.cols(), slow.cols());
                    const double diff = maxAbs(fast - slow);
                    QVERIFY2(diff < 1e-12, qPrintable(QString("%1: %2").arg(text).arg(diff)));
                    // Not vacuous: the backup depends on v.
                    QVERIFY(maxAbs(slow) > 0.1);
                }
            }
            ++specIndex;
        }
        QCOMPARE(specIndex, 3);
    }

    void solveMatchesTabularSoftVi()
    {
        const CtfModel& model = tinyModel();
        const CtfProduct product(model, paperPredicates());
        SoftViConfig config;
        config.gamma = 0.99;
        config.temperature = 0.01;
        config.solver.tolerance = 1e-12;
        for (const char* text : {kSpecs[0], kSpecs[1]}) {
            const ArrivalLabels labels = product.label(spec(text), {});
            const auto fast = product.solve(labels, config);
            const auto slow = solveSoftVi(product.toTabular(labels), config);
            QVERIFY(fast.stats.converged);
            QVERIFY(slow.stats.converged);
            const double dv = (fast.values - slow.values).lpNorm<Eigen::Infinity>();
            const double dp = maxAbs(fast.logPolicy - slow.logPolicy);
            QVERIFY2(dv < 1e-7, qPrintable(QString("%1: V differs by %2").arg(text).arg(dv)));
            QVERIFY2(dp < 1e-7, qPrintable(QString("%1: log pi differs by %2").arg(text).arg(dp)));
            QVERIFY(fast.values.cwiseAbs().maxCoeff() > 1e-3);
        }
    }

    // The vectorised labels are the automaton's step and transitionReward, state by state.
    void vectorisedLabelsEqualTheOneByOneLabels()
    {
        const CtfProduct product(paperModel(), paperPredicates());
        const logic::ExplanationSpace space(loadExperiment(kPaperExperiment).spaceOptions(),
                                            paperPredicates().names());
        automaton::RewardConfig dense;
        dense.kind = automaton::RewardConfig::Kind::Dense;
        dense.trapPenalty = 0.5;
        for (size_t k = 0; k < space.classes().size(); k += 7)
            for (const auto& reward : {automaton::RewardConfig{}, dense}) {
                const auto& e = space.classes()[k].canonical;
                const auto fast = product.label(e, reward, Kernels::Vectorised);
                const auto slow = product.label(e, reward, Kernels::Scalar);
                QVERIFY(fast.arrival == slow.arrival);
                QVERIFY(fast.reward == slow.reward);
            }
    }

    // Several policies at once are each policy on its own.
    void episodeStatsOfSeveralPoliciesAreEachOnItsOwn()
    {
        const CtfModel& model = paperModel();
        const CtfProduct product(model, paperPredicates());
        const ArrivalLabels labels = product.label(spec(kTargetSpec), {});
        SoftViConfig config;
        const Eigen::MatrixXd trained = product.solve(labels, config).logPolicy;
        const Eigen::MatrixXd uniform = Eigen::MatrixXd::Constant(model.stateCount(), kActionCount,
                                                                  -std::log(double(kActionCount)));
        const Eigen::MatrixXd pTrained = trained.array().exp().matrix();
        const Eigen::MatrixXd pUniform = uniform.array().exp().matrix();
        const Eigen::MatrixXd* both[] = {&pTrained, &pUniform};
        Eigen::VectorXd visits, alone;
        const auto together = product.episodeStatsOf(labels, both, &visits);
        QCOMPARE(int(together.size()), 2);
        const auto first = product.episodeStats(labels, trained, &alone);
        const auto second = product.episodeStats(labels, uniform);
        QVERIFY(std::abs(together[0].expectedReturn - first.expectedReturn) < 1e-12);
        QVERIFY(std::abs(together[0].goalProbability - first.goalProbability) < 1e-12);
        QVERIFY(std::abs(together[1].goalProbability - second.goalProbability) < 1e-12);
        QVERIFY(std::abs(together[1].meanLength - second.meanLength) < 1e-9);
        QVERIFY((visits - alone).cwiseAbs().maxCoeff() < 1e-12);
        QVERIFY(first.goalProbability > 0.9); // the trained policy does reach its goal
    }

    void episodeStatsMatchExpectedReturn()
    {
        const CtfModel& model = tinyModel();
        const CtfProduct product(model, paperPredicates());
        SoftViConfig config;
        config.temperature = 0.01;
        const Eigen::MatrixXd uniform = Eigen::MatrixXd::Constant(model.stateCount(), kActionCount,
                                                                  -std::log(double(kActionCount)));
        for (const char* text : {kSpecs[0], kSpecs[1]}) {
            const ArrivalLabels labels = product.label(spec(text), {});
            const Eigen::MatrixXd trained = product.solve(labels, config).logPolicy;
            for (const Eigen::MatrixXd* policy : {&trained, &uniform}) {
                const EpisodeStats stats = product.episodeStats(labels, *policy);
                const TabularMdp mdp = product.toTabular(labels);
                const int horizon = model.rules().maxSteps;
                const double exact =
                    expectedReturn(mdp, *policy, model.initialDistribution(), horizon);
                QVERIFY2(
                    std::abs(stats.expectedReturn - exact) < 1e-9,
                    qPrintable(
                        QString("%1: %2 vs %3").arg(text).arg(stats.expectedReturn).arg(exact)));
                QVERIFY(stats.goalProbability >= 0.0 && stats.trapProbability >= 0.0);
                QVERIFY(stats.endedProbability >= 0.0);
                QVERIFY(stats.goalProbability + stats.trapProbability + stats.endedProbability <=
                        1.0 + 1e-12);
                QVERIFY(stats.meanLength >= 1.0 && stats.meanLength <= horizon);

                // P(goal) and P(trap) are the returns of indicator rewards; the mean length is
                // the return of paying 1 per step.
                ArrivalLabels goalOnly = labels, trapOnly = labels;
                for (int s = 0; s < model.stateCount(); ++s) {
                    goalOnly.reward(s) = labels.arrival[size_t(s)] == Arrival::Goal ? 1.0 : 0.0;
                    trapOnly.reward(s) = labels.arrival[size_t(s)] == Arrival::Trap ? 1.0 : 0.0;
                }
                const double pGoal = expectedReturn(product.toTabular(goalOnly), *policy,
                                                    model.initialDistribution(), horizon);
                const double pTrap = expectedReturn(product.toTabular(trapOnly), *policy,
                                                    model.initialDistribution(), horizon);
                QVERIFY(std::abs(stats.goalProbability - pGoal) < 1e-9);
                QVERIFY(std::abs(stats.trapProbability - pTrap) < 1e-9);
                TabularMdp perStep = mdp;
                for (auto& list : perStep.outcomes)
                    for (auto& o : list)
                        o.reward = 1.0;
                const double length =
                    expectedReturn(perStep, *policy, model.initialDistribution(), horizon);
                QVERIFY(std::abs(stats.meanLength - length) < 1e-9 * horizon);
                if (policy == &uniform)
                    QVERIFY(stats.endedProbability > 0.01); // a random blue runs into red
            }
        }
    }
};

QTEST_APPLESS_MAIN(TestCtfProduct)
#include "tst_ctf_product.moc"
