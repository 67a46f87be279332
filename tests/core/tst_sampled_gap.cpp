// The optimality gap on simulators: the target's Q-values estimated by branching from its sampled
// states, checked against the exact ones on capture-the-flag's model, and the settings' refusals.
#include "env/ctf/ctf_model.h"
#include "env/ctf/ctf_policy.h"
#include "env/ctf/ctf_product.h"
#include "env/ctf/ctf_setup.h"
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "policy/policy_file.h"
#include "search/branch_rollouts.h"
#include "search/categorical.h"
#include "search/exact_evaluator.h"
#include "search/gap_problem.h"
#include "search/rollout_evaluator.h"
#include "util/errors.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;

namespace {

const char* const kTinyMap = LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt";
const char* const kTargetSpec = "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)";
constexpr double kTargetTemperature = 0.02;

nlohmann::json tinyExperiment(int samples, int rollouts, int replicates)
{
    return {{"environment", {{"type", "ctf"}, {"map", kTinyMap}, {"max_steps", 1000}}},
            {"predicates",
             {{{"name", "psi_ba_ra"}, {"feature", "d_ba_ra"}, {"threshold", 1.5}},
              {{"name", "psi_ba_rf"}, {"feature", "d_ba_rf"}, {"threshold", 1.0}},
              {{"name", "psi_ba_bt"}, {"feature", "d_ba_bt"}, {"threshold", 1.0}},
              {{"name", "psi_ra_bf"}, {"feature", "d_ra_bf"}, {"threshold", 1.0}}}},
            {"target", {{"spec", kTargetSpec}}},
            {"evaluation",
             {{"score", "optimality-gap"},
              {"samples", samples},
              {"gap_states", samples},
              {"gap_rollouts", rollouts},
              {"gap_replicates", replicates},
              {"episodes", 200}}}};
}

std::string readFile(const char* path)
{
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

int modelState(const env::ctf::CtfModel& model, const std::vector<double>& saved)
{
    return model.stateIndex(
        {static_cast<int>(saved[0]), static_cast<int>(saved[1]), saved[2] != 0.0});
}

// The tiny board, a target trained by soft value iteration at kTargetTemperature, written as a
// table policy file so that the simulator's evaluator reads it like any target.
struct Tiny {
    Experiment ex;
    std::shared_ptr<const env::ctf::CtfModel> model;
    std::shared_ptr<const learn::CtfProduct> product;
    Eigen::MatrixXd target;
    QTemporaryDir dir;
    std::shared_ptr<const policy::TorchScriptPolicy> policy;

    Tiny(int samples, int rollouts, int replicates)
        : ex(parseExperiment(tinyExperiment(samples, rollouts, replicates).dump(), "tiny.json"))
        , model(search::loadCtfModel(ex))
        , product(std::make_shared<learn::CtfProduct>(*model, ex.predicates))
    {
        LearnerConfig hot = ex.learner;
        hot.temperature = kTargetTemperature;
        target = search::trainTabularPolicy(
            *product, logic::parseExplanation(kTargetSpec, ex.predicates), hot, ex.reward);
        const std::string file = dir.filePath("target.ltp").toStdString();
        policy::saveCtfTablePolicy(file, *model, target, kTargetSpec);
        policy = std::make_shared<const policy::TorchScriptPolicy>(
            policy::TorchScriptPolicy::load(file));
    }
    logic::Explanation spec(const char* text) const
    {
        return logic::parseExplanation(text, ex.predicates);
    }
    // The exact gap on the model states `states` with these weights: the reference the estimate
    // is checked against.
    double exactGap(const logic::Explanation& e, const std::vector<int>& states,
                    const std::vector<double>& weight, double* temperature) const
    {
        const auto labels = product->label(e, ex.reward);
        const Eigen::MatrixXd p = target.array().exp().matrix();
        Eigen::VectorXd klToUniform(product->stateCount());
        for (int s = 0; s < product->stateCount(); ++s)
            klToUniform(s) = std::log(5.0) - search::entropyOfRow(target, s);
        const learn::FixedPointConfig solver;
        const Eigen::MatrixXd qr =
            product->evaluatePolicy(labels, p, Eigen::VectorXd(), 0.99, solver);
        learn::ArrivalLabels unpaid = labels;
        unpaid.reward.setZero();
        const Eigen::MatrixXd qk = product->evaluatePolicy(unpaid, p, klToUniform, 0.99, solver);
        search::GapProblem g;
        const auto n = static_cast<Eigen::Index>(states.size());
        g.qReward.resize(n, 5);
        g.offset.resize(n, 5);
        g.targetMeanReward.resize(n);
        g.targetMeanOffset.resize(n);
        g.constant.resize(n);
        g.weight.resize(n);
        for (Eigen::Index i = 0; i < n; ++i) {
            const int s = states[static_cast<size_t>(i)];
            g.qReward.row(i) = qr.row(s).array();
            g.offset.row(i) = qk.row(s).array();
            g.targetMeanReward(i) = p.row(s).dot(qr.row(s));
            g.targetMeanOffset(i) = p.row(s).dot(qk.row(s));
            g.constant(i) = -search::entropyOfRow(target, s);
            g.weight(i) = weight[static_cast<size_t>(i)];
        }
        const double beta = search::fittedGapBeta(g, 1.0 / 0.003);
        *temperature = 1.0 / beta;
        return (g.weight * search::gapTerms(g, beta)).sum();
    }
};

} // namespace

class TestSampledGap : public QObject {
    Q_OBJECT
private slots:
    // Each atom's Q-values, the mean of its branches, against policy evaluation on the exact
    // model at the same states: within a few standard errors.
    void branchesEstimateTheExactQValues()
    {
        const Tiny t(20, 1, 1);
        const auto task = search::productTaskOf(t.ex, std::nullopt);
        const auto sample = search::sampleTargetStates(*t.policy, task, 20, 7);
        std::vector<int> states(sample.states.size());
        std::iota(states.begin(), states.end(), 0);
        const search::BranchSettings settings{.replicates = 200, .rollouts = 1, .seed = 11};
        const auto rec = search::recordBranches(*t.policy, task, sample, states, settings);
        QCOMPARE(rec.atoms, 5);
        const auto candidate = search::productTaskOf(t.ex, t.spec(kTargetSpec));
        const auto values =
            search::branchValues(rec, search::branchReturns(rec, candidate, 0.99), 0, rec.rollouts);

        const auto e = t.spec(kTargetSpec);
        const auto labels = t.product->label(e, t.ex.reward);
        const Eigen::MatrixXd p = t.target.array().exp().matrix();
        const Eigen::MatrixXd qr =
            t.product->evaluatePolicy(labels, p, Eigen::VectorXd(), 0.99, {});
        int outside = 0, compared = 0;
        double worst = 0.0;
        for (int i = 0; i < rec.states; ++i) {
            const int s = modelState(*t.model, sample.states[static_cast<size_t>(i)]);
            for (int a = 0; a < rec.atoms; ++a) {
                double sum = 0.0, squares = 0.0;
                for (int rep = 0; rep < rec.replicates; ++rep) {
                    const double v = values.reward(rep * rec.states + i, a);
                    sum += v;
                    squares += v * v;
                }
                const double n = rec.replicates, mean = sum / n;
                const double se = std::sqrt(std::max(0.0, squares / n - mean * mean) / n);
                const double error = std::abs(mean - qr(s, a));
                worst = std::max(worst, error);
                if (error > 4.0 * se + 2e-3)
                    qInfo("state %d (t=%g) action %d: %.4f +- %.4f, exact %.4f", s,
                          sample.states[static_cast<size_t>(i)][3], a, mean, se, qr(s, a));
                outside += error > 4.0 * se + 2e-3 ? 1 : 0;
                ++compared;
            }
        }
        QVERIFY2(
            outside == 0,
            qPrintable(
                QString("%1 of %2 Q-values off, worst %3").arg(outside).arg(compared).arg(worst)));
    }

    // The evaluator's gap for the target's formula and for another one, against the exact gap on
    // the same states and weights (the board's time limit raised, so that branches end as the
    // exact model's episodes do): the estimate ranks them as the exact gap does, its bias is
    // bounded, and more branches per atom bring it closer.
    void theEstimatedGapIsCloseToTheExactOne()
    {
        const char* const other = "F(psi_ba_rf) & G(!psi_ba_ra)";
        std::map<std::pair<int, std::string>, double> error;
        for (int rollouts : {2, 16}) {
            const Tiny t(60, rollouts, 3);
            const search::RolloutEvaluator ev(t.ex, t.policy, t.spec(kTargetSpec));
            std::map<std::string, double> estimated;
            for (const char* text : {kTargetSpec, other}) {
                const auto e = t.spec(text);
                const auto r = ev.evaluate(e);
                QVERIFY(r.rankedByGap);
                QVERIFY(std::isnan(r.wkl));
                QCOMPARE(r.learner, std::string("none"));
                QCOMPARE(static_cast<int>(r.replicateWkl.size()), 3);
                QCOMPARE(ev.evaluate(e).gap, r.gap); // seeded: the same branches, the same gap
                const auto b = ev.breakdown(e);
                QCOMPARE(static_cast<int>(b.states.size()), r.evaluatedStates);
                double sum = 0.0;
                for (double c : b.contribution)
                    sum += c;
                QVERIFY(std::abs(sum - r.gap) < 1e-9);
                std::vector<int> states;
                for (int s : b.states)
                    states.push_back(
                        modelState(*t.model, ev.sample().states[static_cast<size_t>(s)]));
                double temperature = 0.0;
                const double exact = t.exactGap(e, states, b.weight, &temperature);
                qInfo("%d rollouts, %s: estimated %.4f (temperature %.4f), exact %.4f "
                      "(temperature %.4f)",
                      rollouts, text, r.gap, r.gapTemperature, exact, temperature);
                estimated[text] = r.gap;
                error[{rollouts, text}] = std::abs(r.gap - exact);
            }
            if (rollouts == 16) // two branches per atom are too noisy to rank these two
                QVERIFY(estimated[kTargetSpec] < estimated[other]);
        }
        for (const std::string text : {kTargetSpec, other}) {
            const double coarse = error[std::pair(2, text)], fine = error[std::pair(16, text)];
            QVERIFY(fine < 0.15);
            QVERIFY(fine < coarse);
        }
    }

    // A box task: the improved policy is read off sampled actions, and shown as the Gaussian of
    // their weighted mean and spread.
    void parkingHasAGapWithoutTraining()
    {
        nlohmann::json j = nlohmann::json::parse(
            readFile(LTLENS_SOURCE_DIR "/resources/experiments/parking_paper.json"));
        j["evaluation"] = {{"score", "optimality-gap"},
                           {"samples", 30},
                           {"gap_states", 6},
                           {"gap_actions", 4},
                           {"gap_rollouts", 2},
                           {"gap_replicates", 2},
                           {"episodes", 10}};
        const Experiment ex = parseExperiment(j.dump(), LTLENS_SOURCE_DIR
                                              "/resources/experiments/parking_paper.json");
        const auto policy =
            std::make_shared<const policy::TorchScriptPolicy>(policy::TorchScriptPolicy::load(
                LTLENS_SOURCE_DIR "/resources/policies/parking_target.pt"));
        const auto spec =
            logic::parseExplanation(j["target"]["spec"].get<std::string>(), ex.predicates);
        const search::RolloutEvaluator ev(ex, policy, spec);
        const auto r = ev.evaluate(spec);
        QVERIFY(std::isfinite(r.gap));
        QVERIFY(r.gapTemperature > 0.0);
        QCOMPARE(static_cast<int>(r.replicateWkl.size()), 2);
        QVERIFY(r.evaluatedStates > 0 && r.evaluatedStates <= 6);
        QVERIFY(std::isfinite(r.targetSatisfaction));
        const auto b = ev.breakdown(spec);
        QCOMPARE(b.candidateProbabilities.size(), b.states.size());
        for (const auto& c : b.candidateProbabilities) // means and log-stds of 2 dimensions
            QCOMPARE(static_cast<int>(c.size()), 4);
    }

    // A deterministic box target has no density to compare: one line naming the file.
    void aDeterministicTargetIsRefused()
    {
        policy::GaussianBatch g;
        g.mean = Eigen::MatrixXd::Zero(3, 2);
        g.logStd = Eigen::MatrixXd::Constant(3, 2, -1.0);
        search::requireActionDensity(g, "target.pt");
        for (double bad : {-std::numeric_limits<double>::infinity(), -25.0,
                           std::numeric_limits<double>::quiet_NaN()}) {
            g.logStd(2, 1) = bad;
            try {
                search::requireActionDensity(g, "target.pt");
                QFAIL("a deterministic target accepted");
            } catch (const InputError& e) {
                QVERIFY2(QString(e.what()).startsWith("target.pt: evaluation.score = "
                                                      "optimality-gap needs the target's action "
                                                      "probabilities"),
                         e.what());
            }
        }
    }

    void settingsAreChecked()
    {
        auto j = tinyExperiment(10, 1, 1);
        for (const auto& [field, value, message] :
             std::vector<std::tuple<std::string, int, std::string>>{
                 {"gap_states", 0, "evaluation.gap_states"},
                 {"gap_actions", 1, "evaluation.gap_actions"},
                 {"gap_rollouts", 0, "evaluation.gap_rollouts"},
                 {"gap_replicates", 0, "evaluation.gap_replicates"}}) {
            auto bad = j;
            bad["evaluation"][field] = value;
            try {
                parseExperiment(bad.dump(), "bad.json");
                QFAIL(qPrintable(QString::fromStdString(field + " accepted")));
            } catch (const InputError& e) {
                QVERIFY2(std::string(e.what()).find(message) != std::string::npos, e.what());
            }
        }
        auto racing = j;
        racing["search"] = {{"strategy", "racing"}};
        try {
            parseExperiment(racing.dump(), "racing.json");
            QFAIL("racing with the gap accepted");
        } catch (const InputError& e) {
            QVERIFY2(std::string(e.what()).find("search.strategy") != std::string::npos, e.what());
        }
    }
};

QTEST_GUILESS_MAIN(TestSampledGap)
#include "tst_sampled_gap.moc"
