// Navigation end to end on small budgets: the rollout evaluator on a navigation target, the
// sampled states the explorer shows, and ltlens-cli's train-target (an LTL spec and the non-LTL
// goal-progress reward) and evaluate on the bundled navigation experiment.
#include "env/navigation/navigation.h"
#include "env/navigation/navigation_environment.h"
#include "exec/worker_pool.h"
#include "experiment/experiment.h"
#include "learn/rl/training_report.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "logic/space.h"
#include "policy/policy_file.h"
#include "search/racing.h"
#include "search/rollout_evaluator.h"
#include "search/run_setup.h"
#include "search/search_runner.h"
#include "support/json_file.h"
#include "support/run_cli.h"
#include "support/small_rl_budget.h"
#include "util/errors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stop_token>

#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;
using nlohmann::json;

namespace {

const char* const kExperiment = LTLENS_SOURCE_DIR "/resources/experiments/navigation_ltl.json";
const char* const kTarget = "F(psi_gl) & G(!psi_hz & !psi_vs)";

// One PPO rollout of 4 x 256 steps per 1024 training steps, one replicate: a few seconds per
// candidate.
const std::vector<std::string>& kSmall = ltlens::testing::kSmallRlBudget;

QStringList smallSettings()
{
    return ltlens::testing::setArguments(kSmall);
}

} // namespace

class TestNavigationSearch : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() { QVERIFY(m_dir.isValid()); }

    void theEvaluatorComparesOnTargetRollouts()
    {
        namespace en = env::navigation;
        const Experiment ex = loadExperiment(kExperiment, kSmall);
        QCOMPARE(ex.environment.type, std::string("navigation"));
        QCOMPARE(ex.environment.maxSteps, 500);
        const search::RunSetup setup = search::prepareRun(ex);
        QVERIFY(setup.targetSpec);
        QVERIFY(setup.views.get() == static_cast<const search::StateViews*>(setup.sampled.get()));
        QVERIFY(setup.sampled);
        QCOMPARE(static_cast<const void*>(setup.sampled.get()),
                 static_cast<const void*>(setup.evaluator.get()));
        const auto& evaluator = dynamic_cast<const search::RolloutEvaluator&>(*setup.evaluator);
        const auto& sample = evaluator.sample();
        QCOMPARE(int(sample.states.size()), 300);
        QCOMPARE(evaluator.sampleSize(), 300);
        QCOMPARE(sample.observations.rows(), Eigen::Index(300));
        QCOMPARE(sample.observations.cols(), Eigen::Index(en::kObservationSize));
        // States the policy acts in: inside the arena, never inside a hazard or the goal (those
        // end the episode before the policy acts again).
        for (const auto& saved : sample.states) {
            const auto s = en::stateFromVector(saved);
            QVERIFY(s.t < en::kMaxSteps);
            QVERIFY(std::abs(s.robot.x) < en::kArenaHalf && std::abs(s.robot.y) < en::kArenaHalf);
            QVERIFY(!en::insideHazard(s) && !en::atGoal(s));
        }

        const auto spec = logic::parseExplanation(kTarget, ex.predicates);
        const search::CandidateEvaluation a = evaluator.evaluate(spec);
        QVERIFY(std::isfinite(a.wkl) && a.wkl >= 0.0);
        QVERIFY(a.evaluatedStates > 0 && a.evaluatedStates <= 300);
        QCOMPARE(a.learner, std::string("ppo"));
        QVERIFY(a.goalProbability + a.trapProbability <= 1.0 + 1e-12);
        QVERIFY(a.meanLength > 0.0 && a.meanLength <= en::kMaxSteps);
        const search::CandidateEvaluation b = evaluator.evaluate(spec);
        QCOMPARE(b.wkl, a.wkl);
        QCOMPARE(b.expectedReturn, a.expectedReturn);

        const search::StateBreakdown d = evaluator.breakdown(spec);
        QCOMPARE(int(d.states.size()), a.evaluatedStates);
        double wkl = 0.0;
        for (size_t k = 0; k < d.states.size(); ++k) {
            wkl += d.contribution[k];
            QCOMPARE(d.targetProbabilities[k].size(), size_t(4));
        }
        QVERIFY(std::abs(wkl - a.wkl) < 1e-9 * std::max(1.0, a.wkl));

        // What the explorer shows of a sampled state: its caption, its scene, and the
        // predicates' robustness, which is the threshold minus the feature.
        const auto s0 = en::stateFromVector(sample.states[0]);
        QVERIFY(QString::fromStdString(evaluator.describeState(0)).startsWith("robot ("));
        QVERIFY(!evaluator.sceneOfState(0).shapes.empty());
        std::array<double, 3> rho{};
        evaluator.predicateRobustness(0, rho);
        const auto f = en::featuresOf(s0);
        QCOMPARE(rho[0], 0.3 - f.robotGoal);
        QCOMPARE(rho[1], 0.2 - f.robotHazards);
        QCOMPARE(rho[2], 0.1 - f.robotVase);
        QCOMPARE(evaluator.actionNames(), (std::vector<std::string>{"left wheel", "right wheel"}));

        // phi_G = psi_hz fails on every sampled state: nothing to compare, no training.
        const auto never = logic::parseExplanation("F(psi_gl) & G(psi_hz)", ex.predicates);
        const auto n = evaluator.evaluate(never);
        QCOMPARE(n.evaluatedStates, 0);
        QCOMPARE(n.wkl, search::kNoStatesWkl);
    }

    // Behavioural fidelity on a simulator: the automaton is run over recorded feature rows, and
    // the figures are Monte Carlo estimates over evaluation.episodes episodes.
    void fidelityIsReadOffRecordedEpisodes()
    {
        const Experiment ex = loadExperiment(kExperiment, kSmall);
        const auto spec = logic::parseExplanation(kTarget, ex.predicates);
        const learn::ProductTask task = search::productTaskOf(ex, spec);

        // Rows are (d_robot_goal, d_robot_hazards, d_robot_vase) after each step.
        search::RecordedEpisodes crafted;
        const auto episode = [&](std::vector<std::array<double, 3>> rows) {
            Eigen::MatrixXd m(Eigen::Index(rows.size()), 3);
            for (size_t r = 0; r < rows.size(); ++r)
                for (int c = 0; c < 3; ++c)
                    m(Eigen::Index(r), c) = rows[r][size_t(c)];
            crafted.steps.push_back(m);
        };
        episode({{1.0, 1.0, 1.0}, {0.1, 1.0, 1.0}}); // goal
        episode({{1.0, 0.1, 1.0}, {0.1, 1.0, 1.0}}); // a hazard first: trap
        episode({{1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}}); // never at the goal
        episode({{0.1, 0.1, 1.0}});                  // goal and hazard in one step: trap
        episode({{0.1, 1.0, 1.0}, {1.0, 0.1, 1.0}}); // goal, then a hazard: already decided
        QCOMPARE(search::satisfactionRate(crafted, task), 0.4);

        // Recorded episodes and rolled-out episodes are the same episodes for the same seed.
        const search::RunSetup setup = search::prepareRun(ex);
        const auto& evaluator = dynamic_cast<const search::RolloutEvaluator&>(*setup.evaluator);
        const auto& target = *evaluator.targetPolicy();
        const auto recorded = search::recordPolicyEpisodes(target, task, 24, 7);
        QCOMPARE(recorded.size(), 24);
        QCOMPARE(search::satisfactionRate(recorded, task),
                 search::rollEpisodes(target, task, 24, 7).goalProbability);

        QCOMPARE(evaluator.targetEpisodes().size(), ex.evaluation.episodes);
        QCOMPARE(evaluator.uniformEpisodes().size(), ex.evaluation.episodes);
        const auto e = evaluator.evaluate(spec);
        QCOMPARE(e.fidelityEpisodes, ex.evaluation.episodes);
        QCOMPARE(e.targetSatisfaction, search::satisfactionRate(evaluator.targetEpisodes(), task));
        QCOMPARE(e.uniformSatisfaction,
                 search::satisfactionRate(evaluator.uniformEpisodes(), task));
        // The target was trained for this formula; wheels driven at random rarely reach the goal.
        QVERIFY2(
            e.targetSatisfaction > e.uniformSatisfaction,
            qPrintable(QString("%1 vs %2").arg(e.targetSatisfaction).arg(e.uniformSatisfaction)));

        // A G part that fails at once is never satisfied, by anyone; no training is needed.
        const auto never =
            evaluator.evaluate(logic::parseExplanation("F(psi_gl) & G(psi_hz)", ex.predicates));
        QCOMPARE(never.targetSatisfaction, 0.0);
        QCOMPARE(never.uniformSatisfaction, 0.0);

        // evaluation.fidelity = false records nothing.
        auto off = ex;
        off.evaluation.fidelity = false;
        const search::RolloutEvaluator quiet(off, evaluator.targetPolicy(), setup.targetSpec);
        QCOMPARE(quiet.targetEpisodes().size(), 0);
        QVERIFY(std::isnan(quiet.evaluate(never.canonical).targetSatisfaction));
    }

    // Racing: halving rounds whose trainings continue, then replicates for the contenders; the
    // same for any thread count, and a finalist's first replicate is the paper path's training.
    void racingHalvesThenAddsReplicates()
    {
        auto settings = kSmall;
        settings.insert(settings.end(), {"learner.ppo.steps=2048", "search.racing_rounds=2",
                                         "learner.max_replicates=2", "evaluation.episodes=4",
                                         "search.strategy=\"racing\""});
        const Experiment ex = loadExperiment(kExperiment, settings);
        QVERIFY(ex.search.strategy == SearchStrategy::Racing);
        const search::RunSetup setup = search::prepareRun(ex);
        const auto& evaluator = dynamic_cast<const search::RolloutEvaluator&>(*setup.evaluator);
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        std::vector<logic::Explanation> candidates;
        for (size_t k = 0; k < space.classes().size() && candidates.size() < 10; k += 9)
            candidates.push_back(space.classes()[k].canonical);
        candidates.push_back(logic::parseExplanation(kTarget, ex.predicates));
        candidates.push_back(candidates.front()); // a repeat runs once

        exec::WorkerPool two(2), one(1);
        int scored = 0;
        std::map<std::string, double> semifinalBest; // spec -> its better training's wKL
        const auto a = search::race(
            evaluator, ex, candidates, two, {}, [&](const search::CandidateEvaluation& e) {
                ++scored;
                if (e.trainedSteps == 1024) {
                    QCOMPARE(int(e.replicateWkl.size()), 2);
                    semifinalBest[e.spec] =
                        *std::min_element(e.replicateWkl.begin(), e.replicateWkl.end());
                }
            });
        QCOMPARE(int(a.rounds.size()), 2);
        QCOMPARE(a.rounds[0].steps, std::int64_t(1024));
        QCOMPARE(a.rounds[0].replicates, 2); // the last halving round: search.semifinal_replicates
        QCOMPARE(a.rounds[1].steps, std::int64_t(2048));
        QCOMPARE(a.rounds[1].replicates, 1);
        // The cut ranks by the better of the two trainings.
        double worstKept = -1.0;
        for (const auto& f : a.finalists)
            worstKept = std::max(worstKept, semifinalBest.at(f.spec));
        for (const auto& e : a.eliminated)
            if (e.evaluatedStates > 0)
                QVERIFY(semifinalBest.at(e.spec) >= worstKept);
        const int trained = a.rounds[0].candidates;
        QCOMPARE(a.rounds[0].survivors, (trained + 1) / 2);
        QCOMPARE(a.rounds[1].candidates, (trained + 1) / 2);
        QCOMPARE(int(a.finalists.size() + a.eliminated.size()), int(candidates.size()) - 1);
        QVERIFY(scored >= trained + a.rounds[1].candidates);
        for (const auto& f : a.finalists) {
            QCOMPARE(f.trainedSteps, std::int64_t(2048));
            QCOMPARE(int(f.replicateWkl.size()), 2);
        }
        int droppedAfterTraining = 0;
        for (const auto& e : a.eliminated)
            if (e.evaluatedStates > 0) {
                QCOMPARE(e.trainedSteps, std::int64_t(1024));
                // Below the full budget nothing is rolled out: the filter is off while racing.
                QVERIFY(std::isnan(e.expectedReturn) && std::isnan(e.goalProbability));
                QVERIFY(e.passedFilter);
                ++droppedAfterTraining;
            }
        for (const auto& f : a.finalists)
            QVERIFY(std::isfinite(f.expectedReturn) && std::isfinite(f.meanLength));
        QCOMPARE(droppedAfterTraining, trained - a.rounds[1].candidates);
        // Trained 1024 steps, then continued to 2048: the paper path's one training of 2048.
        const auto& f = a.finalists.front();
        QCOMPARE(f.replicateWkl[0], evaluator.evaluate(f.canonical).wkl);
        QVERIFY2(a.summary.rfind("racing: ", 0) == 0, a.summary.c_str());
        QVERIFY2(a.summary.find("at 1024 (2 replicates)") != std::string::npos, a.summary.c_str());
        // search.racing_rounds = auto aims at six finalists.
        QCOMPARE(search::racingRoundsFor(1), 1);
        QCOMPARE(search::racingRoundsFor(6), 1);
        QCOMPARE(search::racingRoundsFor(7), 2);
        QCOMPARE(search::racingRoundsFor(48), 4); // navigation: 48 -> 24 -> 12 -> 6
        QCOMPARE(search::racingRoundsFor(96), 5); // parking
        QCOMPARE(search::racingRoundsFor(15360), 10);

        // search.replicated_rounds = 2 of four rounds: the two halving rounds before the final
        // train every candidate twice, the first round once.
        auto four = settings;
        four.insert(four.end(), {"search.racing_rounds=4", "search.replicated_rounds=2"});
        const Experiment exFour = loadExperiment(kExperiment, four);
        const search::RunSetup setupFour = search::prepareRun(exFour);
        const auto c =
            search::race(dynamic_cast<const search::RolloutEvaluator&>(*setupFour.evaluator),
                         exFour, candidates, two, {}, {});
        QCOMPARE(int(c.rounds.size()), 4);
        QCOMPARE(c.rounds[0].replicates, 1);
        QCOMPARE(c.rounds[1].replicates, 2);
        QCOMPARE(c.rounds[2].replicates, 2);
        QCOMPARE(c.rounds[3].replicates, 1);
        QCOMPARE(c.rounds[0].steps, std::int64_t(256));

        // Every training reports while it runs, with its round's steps as the total.
        std::mutex reportMutex;
        std::map<std::int64_t, int> reportsByTotal;
        std::int64_t beyondTotal = 0;
        const auto b = search::race(evaluator, ex, candidates, one, {}, {}, {},
                                    [&](const logic::Explanation&, const learn::TrainProgress& p) {
                                        std::lock_guard lock(reportMutex);
                                        ++reportsByTotal[p.totalSteps];
                                        if (p.steps > p.totalSteps + 1024)
                                            beyondTotal = p.steps;
                                    });
        QCOMPARE(beyondTotal, std::int64_t(0));
        QVERIFY(reportsByTotal[1024] >= a.rounds[0].candidates);
        QVERIFY(reportsByTotal[2048] >= a.rounds[1].candidates);
        QCOMPARE(int(reportsByTotal.size()), 2);
        QCOMPARE(b.finalists.size(), a.finalists.size());
        for (size_t k = 0; k < a.finalists.size(); ++k) {
            QCOMPARE(b.finalists[k].spec, a.finalists[k].spec);
            QCOMPARE(b.finalists[k].replicateWkl, a.finalists[k].replicateWkl);
        }

        // Stopped after three judgements were kept, then run again with what was kept: the
        // kept phases are not trained again, and the race ends as the uninterrupted one did.
        std::map<std::string, search::CandidateEvaluation> kept;
        std::mutex keptMutex;
        std::stop_source stopAfterThree;
        search::RacePhases phases;
        const auto phaseKey = [](const logic::CanonicalKey& k, std::int64_t steps, int reps) {
            return k.toHex() + " " + std::to_string(steps) + " " + std::to_string(reps);
        };
        phases.recall = [&](const logic::CanonicalKey& k, std::int64_t steps,
                            int reps) -> std::optional<search::CandidateEvaluation> {
            std::lock_guard lock(keptMutex);
            const auto it = kept.find(phaseKey(k, steps, reps));
            return it == kept.end() ? std::nullopt : std::optional(it->second);
        };
        phases.keep = [&](const search::CandidateEvaluation& e, std::int64_t steps, int reps) {
            std::lock_guard lock(keptMutex);
            kept.emplace(phaseKey(e.key, steps, reps), e);
            if (kept.size() == 3)
                stopAfterThree.request_stop();
        };
        QVERIFY_THROWS_EXCEPTION(Cancelled, search::race(evaluator, ex, candidates, two,
                                                         stopAfterThree.get_token(), {}, phases));
        const int keptBefore = static_cast<int>(kept.size());
        QVERIFY(keptBefore >= 3 && keptBefore < a.phasesComputed);
        const auto resumed = search::race(evaluator, ex, candidates, two, {}, {}, phases);
        QCOMPARE(resumed.phasesRecalled, keptBefore);
        QCOMPARE(resumed.phasesComputed + resumed.phasesRecalled, a.phasesComputed);
        QCOMPARE(int(kept.size()), a.phasesComputed);
        QCOMPARE(resumed.finalists.size(), a.finalists.size());
        for (size_t k = 0; k < a.finalists.size(); ++k) {
            QCOMPARE(resumed.finalists[k].spec, a.finalists[k].spec);
            QCOMPARE(resumed.finalists[k].replicateWkl, a.finalists[k].replicateWkl);
        }
        QCOMPARE(resumed.eliminated.size(), a.eliminated.size());
        for (size_t k = 0; k < a.eliminated.size(); ++k)
            QCOMPARE(resumed.eliminated[k].wkl, a.eliminated[k].wkl);

        // Through the command line: the run's strategy, and racing refused on an exact model.
        const auto ctf = testing::runCli(
            {"search", LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json", "--set",
             "search.strategy=\"racing\"", "--no-store", "--out", m_dir.filePath("ctf-race")});
        QCOMPARE(ctf.code, 2);
        QVERIFY2(ctf.err.contains("search.strategy = racing needs RL candidates on a simulator"),
                 qPrintable(ctf.err));
    }

    // A search's RL trainings report their learning curve while they run, through
    // SearchEvents::trainingProgress, and only inside the evaluation that trains.
    void trainingsReportWhileTheyRun()
    {
        const Experiment ex = loadExperiment(kExperiment, kSmall);
        const search::RunSetup setup = search::prepareRun(ex);
        exec::WorkerPool pool(1);
        search::EvaluationCache cache;
        std::mutex mutex;
        std::vector<learn::TrainProgress> points;
        std::vector<std::string> specs;
        search::SearchEvents events;
        events.trainingProgress = [&](int start, const logic::Explanation& e,
                                      const learn::TrainProgress& p) {
            std::lock_guard lock(mutex);
            QCOMPARE(start, 7);
            specs.push_back(logic::canonicalString(e, ex.predicates.names()));
            points.push_back(p);
        };
        search::SearchRunner runner(*setup.evaluator, pool, cache, events);
        const auto target = logic::parseExplanation(kTarget, ex.predicates);
        const auto evaluated = runner.evaluateBatch({target}, 7, {});
        QCOMPARE(evaluated.size(), size_t(1));
        QVERIFY(!points.empty());
        for (size_t k = 1; k < points.size(); ++k)
            QVERIFY(points[k].steps > points[k - 1].steps);
        QCOMPARE(points.back().steps, evaluated[0].trainedSteps);
        QCOMPARE(points.back().totalSteps, points.back().steps);
        QCOMPARE(specs.front(), logic::canonicalString(target, ex.predicates.names()));
        QVERIFY(!learn::currentTrainingReport()); // the scope ended with the evaluation
    }

    // A race with a store keeps its phases there, apart from the experiment's evaluations: a
    // second run takes every phase from the store, and an exhaustive run of the same inputs
    // computes every class (no phase at a fraction of the budget passes for an evaluation).
    void aRaceKeepsItsPhasesInTheStore()
    {
        json ex = testing::readJson(kExperiment);
        ex["predicates"].erase(2); // psi_gl and psi_hz: 8 classes
        ex["target"] = {{"spec", "F(psi_gl) & G(!psi_hz)"}};
        const QString file = m_dir.filePath("nav2.json");
        {
            QFile f(file);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(QByteArray::fromStdString(ex.dump()));
        }
        const QString store = m_dir.filePath("race.db");
        QStringList race = {"search", file,    "--store",
                            store,    "--set", "search.strategy=\"racing\""};
        race << smallSettings(); // search.racing_rounds = auto
        auto first = testing::runCli(race + QStringList{"--out", m_dir.filePath("race1")});
        QVERIFY2(first.code == 0, qPrintable(first.err));
        QVERIFY2(first.out.contains(", from the store: 0 ("), qPrintable(first.out));
        auto second = testing::runCli(race + QStringList{"--out", m_dir.filePath("race2")});
        QVERIFY2(second.code == 0, qPrintable(second.err));
        QVERIFY2(second.out.contains("race phases computed: 0, from the store: "),
                 qPrintable(second.out));
        const json a = testing::readJson(m_dir.filePath("race1/results.json"));
        const json b = testing::readJson(m_dir.filePath("race2/results.json"));
        QCOMPARE(b["best"]["spec"], a["best"]["spec"]);
        QCOMPARE(b["best"]["replicate_wkl"], a["best"]["replicate_wkl"]);
        QCOMPARE(b["plausible"], a["plausible"]);
        // A race answers the lowest mean over the replicates: the plausible set's reference.
        QCOMPARE(a["best"]["spec"], a["plausible"]["members"][0]["spec"]);
        QCOMPARE(b["race"], a["race"]);
        // auto: the rounds that bring the trainable classes down to six (here one round, so no
        // halving and no semifinal replicates).
        const json& rounds = a["race"]["rounds"];
        QCOMPARE(int(rounds.size()), search::racingRoundsFor(rounds[0]["candidates"].get<int>()));
        QCOMPARE(rounds.back()["replicates"].get<int>(), 1);
        // The stored run lists the finalists.
        const auto shown = testing::runCli({"runs", store, "show", "1"});
        QVERIFY2(shown.code == 0, qPrintable(shown.err));
        QVERIFY2(shown.out.contains(QString::fromStdString(a["best"]["spec"].get<std::string>())),
                 qPrintable(shown.out));

        QStringList exhaustive = {"exhaustive", file, "--store", store};
        exhaustive << smallSettings();
        const auto all = testing::runCli(exhaustive + QStringList{"--out", m_dir.filePath("all")});
        QVERIFY2(all.code == 0, qPrintable(all.err));
        QVERIFY2(all.out.contains("computed: 8, from the store: 0"), qPrintable(all.out));
    }

    // Without a target spec a candidate is compared only where its own G part holds; one that
    // is trapped from the start must fall to the return filter (docs/environments/navigation.md).
    void theRewardTargetFiltersCandidatesTrappedFromTheStart()
    {
        const Experiment ex = loadExperiment(
            LTLENS_SOURCE_DIR "/resources/experiments/navigation_reward.json", kSmall);
        QCOMPARE(ex.evaluation.returnThreshold, -ex.reward.trapPenalty);
        const search::RunSetup setup = search::prepareRun(ex);
        QVERIFY(!setup.targetSpec);
        const auto vase = logic::parseExplanation("F(psi_gl) & G(psi_vs)", ex.predicates);
        const search::CandidateEvaluation e = setup.evaluator->evaluate(vase);
        // Compared, trained and scored for real (the sample has states at the vase: 28 of 300)...
        QVERIFY(e.evaluatedStates > 0);
        QVERIFY(e.wkl < search::kNoStatesWkl);
        // ...and still out: trapped in every episode.
        QCOMPARE(e.trapProbability, 1.0);
        QVERIFY2(e.expectedReturn < -ex.reward.trapPenalty,
                 qPrintable(QString::number(e.expectedReturn)));
        QVERIFY(!e.passedFilter);
    }

    void trainAnLtlTargetAndEvaluateFromTheCommandLine()
    {
        const QString policy = m_dir.filePath("ltl.pt");
        auto r = testing::runCli(QStringList{"train-target", kExperiment, "--spec", kTarget,
                                             "--seed", "5", "--out", policy, "--quiet"} +
                                 smallSettings());
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.out.contains("P(goal)") && r.out.contains("failures"), qPrintable(r.out));
        const auto loaded = policy::TorchScriptPolicy::load(policy.toStdString());
        QCOMPARE(loaded.info().env, std::string("navigation"));
        QCOMPARE(loaded.info().obsDim, env::navigation::kObservationSize);
        QVERIFY(loaded.info().spec);

        r = testing::runCli(QStringList{"evaluate", kExperiment, "--policy", policy, "--spec",
                                        "F(psi_gl) & G(!psi_hz)", "--json"} +
                            smallSettings());
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json e = json::parse(r.out.toStdString());
        QVERIFY(e.at("wkl").is_number());
        QVERIFY(e.at("evaluated_states").get<int>() > 0);
    }

    void aGoalProgressTargetHasNoSpec()
    {
        const QString policy = m_dir.filePath("reward.pt");
        auto r =
            testing::runCli(QStringList{"train-target", kExperiment, "--reward", "goal-progress",
                                        "--seed", "2", "--out", policy, "--quiet"} +
                            smallSettings());
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.out.startsWith("trained the goal-progress reward with ppo"), qPrintable(r.out));
        QVERIFY(r.out.contains("own goal reached"));
        QVERIFY2(!r.out.contains("P(goal)"), qPrintable(r.out)); // no automaton, no goal
        const auto loaded = policy::TorchScriptPolicy::load(policy.toStdString());
        QVERIFY(!loaded.info().spec);

        // Without a target spec both-non-trap has nothing to filter the target's side with.
        r = testing::runCli(
            QStringList{"evaluate", kExperiment, "--policy", policy, "--spec", kTarget} +
            smallSettings());
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("evaluation.states = both-non-trap needs the target's spec"),
                 qPrintable(r.err));
        r = testing::runCli(QStringList{"evaluate", kExperiment, "--policy", policy, "--spec",
                                        kTarget, "--json", "--set",
                                        "evaluation.states=\"candidate-non-trap\""} +
                            smallSettings());
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY(json::parse(r.out.toStdString()).at("wkl").is_number());
    }

    void badTrainTargetArgumentsAreNamed()
    {
        const QString out = m_dir.filePath("never.pt");
        const char* const parking = LTLENS_SOURCE_DIR "/resources/experiments/parking_paper.json";
        auto r =
            testing::runCli({"train-target", parking, "--reward", "goal-progress", "--out", out});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("--reward goal-progress: parking has no reward of its own"),
                 qPrintable(r.err));
        r = testing::runCli({"train-target", kExperiment, "--reward", "speed", "--out", out});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("--reward speed: navigation's own reward is 'goal-progress'"),
                 qPrintable(r.err));
        r = testing::runCli({"train-target", kExperiment, "--out", out});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("give --spec (or --reward NAME for an environment's own reward)"),
                 qPrintable(r.err));
        r = testing::runCli({"train-target", kExperiment, "--spec", kTarget, "--reward",
                             "goal-progress", "--out", out});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains("excludes"), qPrintable(r.err));
        r = testing::runCli({"train-target", kExperiment, "--reward", "speed", "--out", out});
        QCOMPARE(r.code, 2);
        QVERIFY(!QFile::exists(out));
    }

private:
    QTemporaryDir m_dir;
};

QTEST_GUILESS_MAIN(TestNavigationSearch)
#include "tst_navigation_search.moc"
