// Parking end to end on small budgets: the evaluator on states from target rollouts, and
// ltlens-cli's train-target, evaluate and search on the bundled parking experiment.
#include "env/parking/parking.h"
#include "experiment/experiment.h"
#include "env/parking/parking_environment.h"
#include "logic/parser.h"
#include "policy/policy_file.h"
#include "search/rollout_evaluator.h"
#include "search/run_setup.h"
#include "support/json_file.h"
#include "support/run_cli.h"
#include "support/small_rl_budget.h"
#include "util/errors.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;
using nlohmann::json;

namespace {

const char* const kExperiment = LTLENS_SOURCE_DIR "/resources/experiments/parking_paper.json";
const char* const kTarget = "F(psi_g) & G(!psi_o & !psi_w)";

// One PPO rollout of 4 x 256 steps per 1024 training steps, one replicate: a few seconds per
// candidate.
const std::vector<std::string>& kSmall = ltlens::testing::kSmallRlBudget;

QStringList smallSettings()
{
    return ltlens::testing::setArguments(kSmall);
}

using ltlens::testing::readJson;

} // namespace

class TestParkingSearch : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QVERIFY(m_dir.isValid()); }

    void theEvaluatorComparesOnTargetRollouts()
    {
        const Experiment ex = loadExperiment(kExperiment, kSmall);
        const search::RunSetup setup = search::prepareRun(ex);
        QVERIFY(setup.targetSpec);
        QVERIFY(setup.views.get() == static_cast<const search::StateViews*>(setup.sampled.get()));
        const auto& evaluator = dynamic_cast<const search::RolloutEvaluator&>(*setup.evaluator);
        const auto& sample = evaluator.sample();
        QCOMPARE(int(sample.states.size()), 300);
        QCOMPARE(sample.observations.rows(), Eigen::Index(300));
        for (const auto& saved : sample.states) {
            const auto s = env::parking::stateFromVector(saved);
            QVERIFY(s.t < env::parking::kMaxSteps);
            QVERIFY(std::abs(s.ego.x) < 35.0 && std::abs(s.ego.y) < 21.0);
        }
        QCOMPARE(sample.observations.col(18).cwiseAbs().maxCoeff(), 0.0f); // pending states

        const auto spec = logic::parseExplanation(kTarget, ex.predicates);
        const search::CandidateEvaluation a = evaluator.evaluate(spec);
        QVERIFY(std::isfinite(a.wkl) && a.wkl >= 0.0);
        QCOMPARE(a.utility, -a.wkl);
        QVERIFY(a.evaluatedStates > 0 && a.evaluatedStates <= 300);
        QCOMPARE(a.learner, std::string("ppo"));
        QVERIFY(!a.curveSteps.empty());
        QVERIFY(a.goalProbability + a.trapProbability <= 1.0 + 1e-12);
        // The same candidate again: the same numbers (seeds come from the candidate).
        const search::CandidateEvaluation b = evaluator.evaluate(spec);
        QCOMPARE(b.wkl, a.wkl);
        QCOMPARE(b.expectedReturn, a.expectedReturn);

        // The breakdown adds up to the wKL; a state-independent log-std gives equal weights.
        const search::StateBreakdown d = evaluator.breakdown(spec);
        QCOMPARE(int(d.states.size()), a.evaluatedStates);
        double wkl = 0.0, weights = 0.0;
        for (size_t k = 0; k < d.states.size(); ++k) {
            wkl += d.contribution[k];
            weights += d.weight[k];
            QVERIFY(std::abs(d.weight[k] - d.weight[0]) < 1e-12);
            QCOMPARE(d.targetProbabilities[k].size(), size_t(4)); // mean, log-std per dimension
        }
        QVERIFY(std::abs(weights - 1.0) < 1e-9);
        QVERIFY(std::abs(wkl - a.wkl) < 1e-9 * std::max(1.0, a.wkl));

        // A candidate whose phi_G fails on every sampled state has nothing to compare.
        const auto never = logic::parseExplanation("F(psi_g) & G(psi_w)", ex.predicates);
        const auto n = evaluator.evaluate(never);
        QCOMPARE(n.evaluatedStates, 0);
        QCOMPARE(n.wkl, search::kNoStatesWkl);
        QVERIFY(!n.passedFilter);
    }

    void benchEnvTimesBothBox2dEnvironments()
    {
        for (const QString env : {"parking", "navigation"}) {
            const auto r = testing::runCli({"bench-env", env, "--steps", "2000", "--seed", "3"});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QVERIFY(r.out.startsWith(env + ", 1 thread"));
            QVERIFY(r.out.contains("simulator:") && r.out.contains("product task:"));
        }
        // An experiment file names any simulator environment, with its predicates and target.
        const auto file = testing::runCli({"bench-env", kExperiment, "--steps", "2000"});
        QVERIFY2(file.code == 0, qPrintable(file.err));
        QVERIFY2(file.out.startsWith("parking, 1 thread, random actions, 2000 policy steps (box 2, "
                                     "observation 18, 4 features)"),
                 qPrintable(file.out));
        // Capture-the-flag's simulator needs its map: an experiment names it.
        const auto noMap = testing::runCli({"bench-env", "ctf"});
        QCOMPARE(noMap.code, 2);
        QVERIFY2(noMap.err.contains("bench-env: ctf has no default for a setting (map: missing "
                                    "required field): give an experiment file"),
                 qPrintable(noMap.err));
        const auto ctf = testing::runCli(
            {"bench-env", LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json", "--steps",
             "2000"});
        QVERIFY2(ctf.code == 0, qPrintable(ctf.err));
        QVERIFY2(ctf.out.startsWith("ctf, 1 thread, random actions, 2000 policy steps (discrete 5, "
                                    "observation 5, 6 features)"),
                 qPrintable(ctf.out));
        const auto bad = testing::runCli({"bench-env", "mars"});
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.contains("bench-env: 'mars' is neither an environment built in nor an "
                                  "experiment file"),
                 qPrintable(bad.err));
    }

    void episodesEndAtTheGoalTheTrapOrTheTimeLimit()
    {
        using search::EpisodeEnd;
        using search::episodeEnd;
        // Driving fast into a wall can reach F(psi_w) and touch the wall in one step: that
        // episode satisfied its formula and counts as a goal, not also as a trap.
        QVERIFY(episodeEnd(automaton::Fspa::kGoal, true) == EpisodeEnd::Goal);
        QVERIFY(episodeEnd(automaton::Fspa::kGoal, false) == EpisodeEnd::Goal);
        QVERIFY(episodeEnd(automaton::Fspa::kTrap, false) == EpisodeEnd::Trap);
        QVERIFY(episodeEnd(automaton::Fspa::kPending, true) == EpisodeEnd::Trap);
        QVERIFY(episodeEnd(automaton::Fspa::kPending, false) == EpisodeEnd::TimeLimit);
    }

    void theBestReturnReplicateIsKept()
    {
        // Replicate k trains with the seed of (learner.seed, spec#k), so one replicate gives
        // replicate 0 alone; two replicates by return keep whichever returns more.
        auto settings = kSmall;
        settings.push_back("learner.keep_replicate=most-entropic");
        const Experiment one = loadExperiment(kExperiment, settings);
        settings.push_back("learner.ppo.replicates=2");
        settings.push_back("learner.keep_replicate=best-return");
        const Experiment two = loadExperiment(kExperiment, settings);
        QCOMPARE(int(two.learner.keepReplicate), int(LearnerConfig::KeepReplicate::BestReturn));
        const auto spec = logic::parseExplanation("F(psi_g) & G(!psi_w)", one.predicates);
        const auto a = search::prepareRun(one).evaluator->evaluate(spec);
        const auto b = search::prepareRun(two).evaluator->evaluate(spec);
        QCOMPARE(b.sweeps, 2 * a.sweeps);
        QVERIFY2(b.expectedReturn >= a.expectedReturn,
                 qPrintable(QString("%1 < %2").arg(b.expectedReturn).arg(a.expectedReturn)));
        // The written experiment says which replicate it keeps; the default is not written.
        QCOMPARE(toJson(two).at("learner").value("keep_replicate", ""), std::string("best-return"));
        QVERIFY(!toJson(one).at("learner").contains("keep_replicate"));
    }

    // The paper's Algorithm 2: of N_rep replicates, the one with the highest utility (lowest
    // wKL) scores the candidate; never worse than replicate 0 alone or the most entropic one.
    void theBestUtilityReplicateIsKept()
    {
        auto settings = kSmall;
        const Experiment one = loadExperiment(kExperiment, settings);
        settings.push_back("learner.ppo.replicates=2");
        const Experiment entropic = loadExperiment(kExperiment, settings);
        settings.push_back("learner.keep_replicate=best-utility");
        const Experiment two = loadExperiment(kExperiment, settings);
        QCOMPARE(int(two.learner.keepReplicate), int(LearnerConfig::KeepReplicate::BestUtility));
        const auto spec = logic::parseExplanation("F(psi_g) & G(!psi_w)", one.predicates);
        const auto a = search::prepareRun(one).evaluator->evaluate(spec);
        const auto e = search::prepareRun(entropic).evaluator->evaluate(spec);
        const auto b = search::prepareRun(two).evaluator->evaluate(spec);
        QCOMPARE(b.sweeps, 2 * a.sweeps);
        QVERIFY2(b.wkl <= a.wkl, qPrintable(QString("%1 > %2").arg(b.wkl).arg(a.wkl)));
        QVERIFY2(b.wkl <= e.wkl, qPrintable(QString("%1 > %2").arg(b.wkl).arg(e.wkl)));
        // Every replicate's figures are reported, replicate 0 being the one-replicate training;
        // the two rules see the same trainings and keep the closest or the most entropic.
        QVERIFY(a.replicateWkl.empty());
        QCOMPARE(b.replicateWkl.size(), size_t(2));
        QCOMPARE(b.replicateWkl[0], a.wkl);
        QCOMPARE(e.replicateWkl, b.replicateWkl);
        QCOMPARE(e.replicateEntropy, b.replicateEntropy);
        const int closest = b.replicateWkl[1] < b.replicateWkl[0] ? 1 : 0;
        QCOMPARE(b.keptReplicate, closest);
        QCOMPARE(b.wkl, b.replicateWkl[size_t(closest)]);
        const int widest = e.replicateEntropy[1] > e.replicateEntropy[0] ? 1 : 0;
        QCOMPARE(e.keptReplicate, widest);
        QCOMPARE(e.wkl, e.replicateWkl[size_t(widest)]);
        QCOMPARE(e.entropy, e.replicateEntropy[size_t(widest)]);
        // The kept replicate is one of the two, and its breakdown says the same.
        double sum = 0.0;
        for (double c : search::prepareRun(two).evaluator->breakdown(spec).contribution)
            sum += c;
        QVERIFY(std::abs(sum - b.wkl) < 1e-9 * std::max(1.0, b.wkl));
        QCOMPARE(toJson(two).at("learner").value("keep_replicate", ""),
                 std::string("best-utility"));
        QCOMPARE(loadExperiment(kExperiment, {"learner.keep_replicate=best-utility"})
                     .learner.keepReplicate,
                 LearnerConfig::KeepReplicate::BestUtility);
    }

    // Common random numbers: with shared seeds, two formulas whose rewards and automata agree
    // everywhere (psi_h is psi_g under another name) train the same network on the same
    // episodes; with per-formula seeds their trainings differ.
    void sharedSeedsTrainEqualRewardsAlike()
    {
        std::ifstream in(kExperiment);
        auto doc = nlohmann::json::parse(in);
        auto twin = doc.at("predicates").at(0);
        twin["name"] = "psi_h";
        doc["predicates"].push_back(twin);
        auto settings = kSmall;
        const Experiment own = parseExperiment(doc.dump(), kExperiment, settings);
        settings.push_back("learner.candidate_seeds=shared");
        const Experiment shared = parseExperiment(doc.dump(), kExperiment, settings);
        const auto a = logic::parseExplanation("F(psi_g) & G(!psi_w)", own.predicates);
        const auto b = logic::parseExplanation("F(psi_h) & G(!psi_w)", own.predicates);
        const auto sharedRun = search::prepareRun(shared);
        const auto sa = sharedRun.evaluator->evaluate(a);
        const auto sb = sharedRun.evaluator->evaluate(b);
        QVERIFY(sa.spec != sb.spec);
        QCOMPARE(sa.wkl, sb.wkl);
        QCOMPARE(sa.expectedReturn, sb.expectedReturn);
        QCOMPARE(sa.curveReturns, sb.curveReturns);
        const auto ownRun = search::prepareRun(own);
        const auto oa = ownRun.evaluator->evaluate(a);
        const auto ob = ownRun.evaluator->evaluate(b);
        QVERIFY2(oa.wkl != ob.wkl, qPrintable(QString::number(oa.wkl)));
        QVERIFY(oa.wkl != sa.wkl);
    }

    void badParkingSettingsAreNamed()
    {
        const auto errorOf = [](const std::vector<std::string>& settings) -> QString {
            try {
                search::prepareRun(loadExperiment(kExperiment, settings));
            } catch (const InputError& e) {
                return e.what();
            }
            return {};
        };
        auto settings = kSmall;
        settings.push_back("evaluation.states=target-visits");
        QVERIFY(errorOf(settings).startsWith("evaluation.states = target-visits needs an exact"));
        settings = kSmall;
        settings.push_back("learner.type=soft-vi");
        QVERIFY(errorOf(settings).contains("soft-vi needs an enumerable environment"));
        // Commands for capture-the-flag only say so.
        const auto bench = testing::runCli({"bench", kExperiment});
        QCOMPARE(bench.code, 2);
        QVERIFY2(bench.err.trimmed() ==
                     QString("ltlens-cli: %1: environment.type: bench times exact candidates, "
                             "and parking has no exact model (see bench-env)")
                         .arg(kExperiment),
                 qPrintable(bench.err));
        // A capture-the-flag policy is refused with what differs.
        const std::filesystem::path ctf =
            LTLENS_SOURCE_DIR "/resources/policies/ctf_paper_target.pt";
        try {
            search::prepareRun(loadExperiment(kExperiment, kSmall), ctf);
            QFAIL("a capture-the-flag policy was taken for parking");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).endsWith(
                         "policy is for environment 'ctf', the experiment's is 'parking'"),
                     e.what());
        }
    }

    void trainEvaluateAndSearchFromTheCommandLine()
    {
        const QString policy = m_dir.filePath("target.pt");
        auto r = testing::runCli(QStringList{"train-target", kExperiment, "--spec", kTarget,
                                             "--seed", "7", "--out", policy, "--quiet"} +
                                 smallSettings());
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(r.out.contains("P(goal)"));
        const auto loaded = policy::TorchScriptPolicy::load(policy.toStdString());
        QCOMPARE(loaded.info().env, std::string("parking"));
        QCOMPARE(loaded.info().obsDim, 19);
        QVERIFY(loaded.info().actionKind == policy::ActionKind::Gaussian);
        QVERIFY(loaded.info().spec);

        r = testing::runCli(QStringList{"evaluate", kExperiment, "--policy", policy, "--spec",
                                        "F(psi_g) & G(!psi_w)", "--json"} +
                            smallSettings());
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json e = json::parse(r.out.toStdString());
        QVERIFY(e.at("wkl").is_number());
        QCOMPARE(e.at("evaluated_states").get<int>() > 0, true);

        const QString out = m_dir.filePath("search");
        r = testing::runCli(QStringList{"search", kExperiment, "--policy", policy, "--starts", "2",
                                        "--threads", "2", "--out", out, "--quiet"} +
                                smallSettings(),
                            600000);
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json j = readJson(out + "/results.json");
        QCOMPARE(j.at("space").at("classes").get<int>(), 96);
        QCOMPARE(int(j.at("searches").size()), 2);
        const int evaluated = int(j.at("evaluations").size());
        QVERIFY(evaluated > 2 && evaluated <= 96);
        for (const auto& ev : j.at("evaluations"))
            QVERIFY(ev.at("wkl").is_number());
        // Again: everything comes from the store.
        r = testing::runCli(QStringList{"search", kExperiment, "--policy", policy, "--starts", "2",
                                        "--threads", "2", "--out", out} +
                                smallSettings(),
                            600000);
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.out.contains(QString("computed: 0, from the store: %1").arg(evaluated)),
                 qPrintable(r.out));
    }

private:
    QTemporaryDir m_dir;
};

QTEST_GUILESS_MAIN(TestParkingSearch)
#include "tst_parking_search.moc"
