#include "env/ctf/ctf_environment.h"
#include "env/ctf/ctf_setup.h"
#include "env/registry.h"
#include "exec/seeding.h"
#include "experiment/experiment.h"
#include "logic/predicate.h"
#include "logic/space.h"
#include "search/memory_estimate.h"
#include "support/special_files.h"
#include "util/errors.h"
#include "util/memory_limit.h"

#include <nlohmann/json.hpp>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include <sys/stat.h>

using namespace ltlens;

namespace {
const std::string kMinimal = R"({
  "environment": {"type": "ctf", "map": "maps/board.txt"},
  "predicates": [
    {"name": "a", "feature": "d_ba_rf", "threshold": 1.0},
    {"name": "b", "feature": "d_ra_bf", "threshold": 1.0}
  ]
})";

// kMinimal with b as f(s) > c.
const std::string kGreater = R"({
  "environment": {"type": "ctf", "map": "maps/board.txt"},
  "predicates": [
    {"name": "a", "feature": "d_ba_rf", "threshold": 1.0},
    {"name": "b", "feature": "d_ra_bf", "threshold": 1.0, "comparison": ">"}
  ]
})";

QString errorOf(const std::string& text, const std::vector<std::string>& overrides = {})
{
    try {
        parseExperiment(text, "exp.json", overrides);
    } catch (const InputError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}
} // namespace

class TestExperiment : public QObject {
    Q_OBJECT
private slots:
    void bundledPaperExperiment()
    {
        const Experiment e =
            loadExperiment(LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json");
        QCOMPARE(e.name, std::string("ctf-paper"));
        QCOMPARE(e.predicates.size(), 4);
        QCOMPARE(e.predicates[0].threshold, 1.5);
        QVERIFY(std::filesystem::exists(env::ctf::ctfEnvironment(e.environment).mapFile()));
        QCOMPARE(e.search.starts, 10);
        QVERIFY(e.search.clauses);
        QCOMPARE(e.learner.temperature, 0.003);
        QVERIFY(e.target.policy.has_value());
        QVERIFY(std::filesystem::exists(*e.target.policy));
    }

    void bundledParkingExperiment()
    {
        const Experiment e =
            loadExperiment(LTLENS_SOURCE_DIR "/resources/experiments/parking_paper.json");
        QCOMPARE(e.environment.type, std::string("parking"));
        QVERIFY(!e.environment.exact());
        QVERIFY(!e.environment.builtin->exact);
        QCOMPARE(e.predicates.size(), 3);
        QCOMPARE(e.predicates[1].feature, std::string("d_ego_other"));
        QCOMPARE(e.predicates[2].threshold, 4.0);
        QCOMPARE(e.learner.type, std::string("ppo"));
        QCOMPARE(e.learner.ppo.steps, std::int64_t(2000000));
        QVERIFY(e.reward.kind == automaton::RewardConfig::Kind::Dense);
        QCOMPARE(e.evaluation.samples, 5000);
        QVERIFY(!e.search.clauses);
        QCOMPARE(e.search.starts, 8);
        QCOMPARE(logic::ExplanationSpace(e.spaceOptions(), e.predicates.names()).classCount(), 96);
        // Round trip: the environment keeps only its type.
        const auto j = toJson(e);
        QCOMPARE(j.at("environment"), nlohmann::json({{"type", "parking"}}));
        QCOMPARE(toJson(parseExperiment(j.dump(), e.file)), j);
    }

    // Parking's settings() gives every default; they are written back (and so key the run
    // store) only where they differ, so that explicit defaults and none share stored results
    // with the runs made before the lot became settings.
    void parkingSettingsAreWrittenWhereTheyDiffer()
    {
        const std::string none = R"x({"environment": {"type": "parking"}, "predicates": [
            {"name": "a", "feature": "d_ego_goal", "threshold": 1},
            {"name": "b", "feature": "d_ego_wall", "threshold": 4}]})x";
        const Experiment paper = parseExperiment(none, "dir/exp.json");
        QCOMPARE(toJson(paper).at("environment"), nlohmann::json({{"type", "parking"}}));
        const nlohmann::json defaults = nlohmann::json::parse(paper.environment.settingsJson);
        QCOMPARE(defaults.at("walls").at("x"), nlohmann::json(35.0));
        nlohmann::json text = nlohmann::json::parse(none);
        text["environment"]["settings"] = defaults;
        QCOMPARE(toJson(parseExperiment(text.dump(), "dir/exp.json")), toJson(paper));
        text["environment"]["settings"] = {{"goal_spot", 3}};
        const Experiment moved = parseExperiment(text.dump(), "dir/exp.json");
        const auto written = toJson(moved).at("environment").at("settings");
        QCOMPARE(written.at("goal_spot"), nlohmann::json(3));
        QCOMPARE(written.at("walls"), defaults.at("walls"));
        QCOMPARE(toJson(parseExperiment(toJson(moved).dump(), "dir/exp.json")), toJson(moved));
    }

    void bundledNavigationExperiments()
    {
        for (const char* name : {"navigation_ltl.json", "navigation_reward.json"}) {
            const Experiment e =
                loadExperiment(std::string(LTLENS_SOURCE_DIR) + "/resources/experiments/" + name);
            QCOMPARE(e.environment.type, std::string("navigation"));
            QCOMPARE(e.environment.maxSteps, 500);
            QCOMPARE(e.predicates.size(), 3);
            QCOMPARE(e.predicates[2].feature, std::string("d_robot_vase"));
            QCOMPARE(logic::ExplanationSpace(e.spaceOptions(), e.predicates.names()).classCount(),
                     96);
            const auto j = toJson(e);
            QCOMPARE(j.at("environment"), nlohmann::json({{"type", "navigation"}}));
            QCOMPARE(toJson(parseExperiment(j.dump(), e.file)), j);
        }
    }

    void trapPenaltyIsWrittenOnlyWhenSet()
    {
        const Experiment paper = parseExperiment(kMinimal, "dir/exp.json");
        QCOMPARE(paper.reward.trapPenalty, 0.0);
        QVERIFY(!toJson(paper).at("reward").contains("trap_penalty"));
        const Experiment set =
            parseExperiment(kMinimal, "dir/exp.json", {"reward.trap_penalty=0.5"});
        QCOMPARE(set.reward.trapPenalty, 0.5);
        QCOMPARE(toJson(set).at("reward").at("trap_penalty").get<double>(), 0.5);
        QCOMPARE(parseExperiment(toJson(set).dump(), "dir/exp.json").reward.trapPenalty, 0.5);
    }

    void endPenaltyIsWrittenOnlyWhenSet()
    {
        const std::string parking = R"x({"environment": {"type": "parking"}, "predicates": [
            {"name": "a", "feature": "d_ego_goal", "threshold": 1},
            {"name": "b", "feature": "d_ego_wall", "threshold": 4}],
            "target": {"spec": "F(a) & G(!b)"}})x";
        const Experiment paper = parseExperiment(parking, "dir/exp.json");
        QCOMPARE(paper.reward.endPenalty, 0.0);
        QVERIFY(!toJson(paper).at("reward").contains("end_penalty"));
        const Experiment set = parseExperiment(parking, "dir/exp.json", {"reward.end_penalty=4"});
        QCOMPARE(set.reward.endPenalty, 4.0);
        QCOMPARE(toJson(set).at("reward").at("end_penalty").get<double>(), 4.0);
        QCOMPARE(parseExperiment(toJson(set).dump(), "dir/exp.json").reward.endPenalty, 4.0);
    }

    // Per-formula seeds are the rule older runs were made with, so they stay the unwritten
    // default; shared seeds give every candidate's replicate k the same seed, and replicates
    // still differ from each other.
    void candidateSeedsAreSharedOnlyWhenAsked()
    {
        const Experiment own = parseExperiment(kMinimal, "dir/exp.json", {R"(learner.type="ppo")"});
        QCOMPARE(int(own.learner.candidateSeeds), int(LearnerConfig::CandidateSeeds::PerFormula));
        QVERIFY(!toJson(own).at("learner").contains("candidate_seeds"));
        QVERIFY(own.learner.candidateSeed("F(a) & G(b)", "0") !=
                own.learner.candidateSeed("F(a) & G(!b)", "0"));
        QCOMPARE(own.learner.candidateSeed("F(a) & G(b)", "1"),
                 exec::deriveSeed(own.learner.seed, "F(a) & G(b)#1"));
        const Experiment shared =
            parseExperiment(kMinimal, "dir/exp.json",
                            {R"(learner.type="ppo")", R"(learner.candidate_seeds="shared")"});
        QCOMPARE(int(shared.learner.candidateSeeds), int(LearnerConfig::CandidateSeeds::Shared));
        QCOMPARE(shared.learner.candidateSeed("F(a) & G(b)", "0"),
                 shared.learner.candidateSeed("F(a) & G(!b)", "0"));
        QVERIFY(shared.learner.candidateSeed("F(a) & G(b)", "0") !=
                shared.learner.candidateSeed("F(a) & G(b)", "1"));
        QVERIFY(shared.learner.candidateSeed("F(a) & G(b)", "0") !=
                own.learner.candidateSeed("F(a) & G(b)", "0"));
        QCOMPARE(toJson(shared).at("learner").at("candidate_seeds"), nlohmann::json("shared"));
        QCOMPARE(int(parseExperiment(toJson(shared).dump(), "dir/exp.json").learner.candidateSeeds),
                 int(LearnerConfig::CandidateSeeds::Shared));
    }

    // Older experiments and stored runs have no features field; it appears only when set.
    void inputFeaturesAreWrittenOnlyWhenSet()
    {
        const Experiment plain =
            parseExperiment(kMinimal, "dir/exp.json", {R"(learner.type="ppo")"});
        QCOMPARE(plain.learner.ppo.features, std::string("observation"));
        QVERIFY(!toJson(plain).at("learner").at("ppo").contains("features"));
        const Experiment cells = parseExperiment(
            kMinimal, "dir/exp.json", {R"(learner.type="ppo")", R"(learner.ppo.features="cells")"});
        QCOMPARE(cells.learner.ppo.features, std::string("cells"));
        QCOMPARE(toJson(cells).at("learner").at("ppo").at("features"), nlohmann::json("cells"));
        QCOMPARE(parseExperiment(toJson(cells).dump(), "dir/exp.json").learner.ppo.features,
                 std::string("cells"));
    }

    void defaults()
    {
        const Experiment e = parseExperiment(kMinimal, "dir/exp.json");
        QCOMPARE(env::ctf::ctfEnvironment(e.environment).mapFile(),
                 std::filesystem::path("dir/maps/board.txt"));
        QVERIFY(e.environment.exact());
        QCOMPARE(e.environment.maxSteps, 200);
        QCOMPARE(e.learner.gamma, 0.99);
        QCOMPARE(e.evaluation.returnThreshold, 0.05);
        QVERIFY(e.evaluation.kl == KlDirection::CandidateTarget);
        QCOMPARE(e.search.extensionSteps, 3);
        QVERIFY(e.reward.kind == automaton::RewardConfig::Kind::Sparse);
        QCOMPARE(e.search.racingRounds, 0); // auto: from the number of trainable classes
        QCOMPARE(e.search.semifinalReplicates, 2);
        QCOMPARE(e.search.replicatedRounds, 1);
    }

    void toJsonRoundTrips()
    {
        const Experiment e = parseExperiment(kMinimal, "dir/exp.json",
                                             {"search.starts=3", "learner.temperature=0.01"});
        const auto j = toJson(e);
        QCOMPARE(j["environment"]["map"].get<std::string>(), std::string("maps/board.txt"));
        const Experiment again = parseExperiment(j.dump(), "dir/exp.json");
        QCOMPARE(again.search.starts, 3);
        QCOMPARE(again.learner.temperature, 0.01);
        QCOMPARE(toJson(again), j);
        QCOMPARE(j["search"]["racing_rounds"].get<std::string>(), std::string("auto"));
        const Experiment fixed = parseExperiment(
            kMinimal, "dir/exp.json", {"search.racing_rounds=3", "search.semifinal_replicates=1"});
        QCOMPARE(toJson(fixed)["search"]["racing_rounds"].get<int>(), 3);
        QCOMPARE(parseExperiment(toJson(fixed).dump(), "dir/exp.json").search.semifinalReplicates,
                 1);
    }

    // Every field, defaults included, for the explorer's editor: it reads back as the same
    // experiment.
    void completeJsonHasEveryFieldAndRoundTrips()
    {
        for (const char* file : {"ctf_paper.json", "parking_paper.json", "navigation_ltl.json"}) {
            const Experiment e = loadExperiment(
                std::filesystem::path(LTLENS_SOURCE_DIR "/resources/experiments") / file);
            const auto all = toCompleteJson(e);
            for (const char* field : {"max_replicates", "keep_replicate", "candidate_seeds"})
                QVERIFY2(all["learner"].contains(field), field);
            QVERIFY(all["learner"]["ppo"].contains("hidden"));
            QVERIFY(all["learner"]["sac"].contains("tau"));
            QVERIFY(all["reward"].contains("trap_penalty"));
            QCOMPARE(toJson(parseExperiment(all.dump(), e.file)), toJson(e));
        }
    }

    void rlLearnerSettingsRoundTrip()
    {
        const Experiment e = parseExperiment(
            kMinimal, "dir/exp.json",
            {"learner.type=ppo", "learner.ppo.hidden=[32,16]", "learner.ppo.steps=5000",
             "learner.ppo.normalize_observations=true", "learner.seed=9",
             "evaluation.states=target-visits", "learner.calibrate_temperature=true"});
        QCOMPARE(e.learner.type, std::string("ppo"));
        QCOMPARE(e.learner.ppo.hidden, (std::vector<int>{32, 16}));
        QCOMPARE(e.learner.ppo.steps, std::int64_t(5000));
        QVERIFY(e.learner.ppo.normalizeObservations);
        QCOMPARE(e.learner.seed, std::uint64_t(9));
        QVERIFY(e.learner.calibrateTemperature);
        QVERIFY(e.evaluation.states == EvaluationStates::TargetVisits);
        const auto j = toJson(e);
        QVERIFY(j["learner"].contains("ppo"));
        QVERIFY(!j["learner"].contains("sac")); // only the learner in use
        const Experiment again = parseExperiment(j.dump(), "dir/exp.json");
        QCOMPARE(toJson(again), j);
        const Experiment sac =
            parseExperiment(kMinimal, "dir/exp.json", {"learner.type=sac", "learner.sac.her=true"});
        QVERIFY(sac.learner.sac.her);
        QCOMPARE(toJson(parseExperiment(toJson(sac).dump(), "dir/exp.json")), toJson(sac));
    }

    void overrides()
    {
        const Experiment e = parseExperiment(
            kMinimal, "exp.json", {"search.seed=7", "evaluation.kl=target||candidate", "name=x"});
        QCOMPARE(e.search.seed, std::uint64_t(7));
        QVERIFY(e.evaluation.kl == KlDirection::TargetCandidate);
        QCOMPARE(e.name, std::string("x"));
        QVERIFY(errorOf(kMinimal, {"search.starts"}).contains("expected key.path=value"));
        QVERIFY(errorOf(kMinimal, {"search.stars=3"}).contains("search.stars: unknown field"));
        QVERIFY(
            errorOf(kMinimal, {"learner.temperature=1e99999"}).contains("the number is too large"));
    }

    void comparisonsGiveMirroredRobustness()
    {
        const Experiment e = parseExperiment(kGreater, "exp.json");
        const auto& less = e.predicates[0];
        const auto& greater = e.predicates[1];
        QVERIFY(less.comparison == logic::Comparison::Less);
        QVERIFY(greater.comparison == logic::Comparison::Greater);
        QCOMPARE(less.robustness(0.25), 0.75);
        QCOMPARE(less.robustness(1.75), -0.75);
        QCOMPARE(greater.robustness(0.25), -0.75);
        QCOMPARE(greater.robustness(1.75), 0.75);
        // At the threshold neither holds (the tie rule), for either direction.
        QCOMPARE(greater.robustness(1.0), 0.0);
        QCOMPARE(less.robustness(1.0), 0.0);
    }

    void comparisonRoundTripsAndIsWrittenOnlyForGreater()
    {
        const auto j = toJson(parseExperiment(kGreater, "dir/exp.json"));
        QCOMPARE(j["predicates"][1]["comparison"], nlohmann::json(">"));
        QVERIFY(!j["predicates"][0].contains("comparison"));
        const Experiment again = parseExperiment(j.dump(), "dir/exp.json");
        QVERIFY(again.predicates[1].comparison == logic::Comparison::Greater);
        QVERIFY(again.predicates[0].comparison == logic::Comparison::Less);
        QCOMPARE(toJson(again), j);
        // An explicit "<" is the default and is not written back.
        const std::string explicitLess = R"({
          "environment": {"type": "ctf", "map": "maps/board.txt"},
          "predicates": [{"name": "a", "feature": "d_ba_rf", "threshold": 1.0, "comparison": "<"},
                         {"name": "b", "feature": "d_ra_bf", "threshold": 1.0}]})";
        QCOMPARE(toJson(parseExperiment(explicitLess, "dir/exp.json")),
                 toJson(parseExperiment(kMinimal, "dir/exp.json")));
    }

    void anOldExperimentWritesItsPredicatesAsBefore()
    {
        // The bytes that run stores and results.json files of experiments without a comparison
        // hold; they must not change.
        QCOMPARE(toJson(parseExperiment(kMinimal, "dir/exp.json")).at("predicates").dump(),
                 std::string(R"([{"feature":"d_ba_rf","name":"a","threshold":1.0},)"
                             R"({"feature":"d_ra_bf","name":"b","threshold":1.0}])"));
    }

    void badInputNamesFileAndField_data()
    {
        QTest::addColumn<QString>("text");
        QTest::addColumn<QString>("expected");
        auto with = [](const std::string& extra) {
            std::string t = kMinimal;
            t.insert(t.rfind('}'), "," + extra);
            return QString::fromStdString(t);
        };
        QTest::newRow("wrong type") << with(R"("search": {"starts": "ten"})")
                                    << "exp.json: search.starts: expected an integer, got a string";
        QTest::newRow("int overflow")
            << with(R"("search": {"starts": 4294967297})")
            << "exp.json: search.starts: the integer 4294967297 is too large";
        QTest::newRow("int64 overflow") << with(R"("learner": {"seed": 18446744073709551615})")
                                        << "exp.json: learner.seed: the integer is too large";
        QTest::newRow("negative seed")
            << with(R"("learner": {"seed": -1})") << "exp.json: learner.seed:";
        // The rest of docs/errors.md's experiment paths.
        QTest::newRow("string of another type")
            << with(R"("name": 3)") << "exp.json: name: expected a string, got an integer";
        QTest::newRow("number of another type")
            << with(R"("learner": {"gamma": "high"})")
            << "exp.json: learner.gamma: expected a number, got a string";
        QTest::newRow("boolean of another type")
            << with(R"("search": {"clauses": 1})")
            << "exp.json: search.clauses: expected true or false, got an integer";
        QTest::newRow("map missing")
            << R"({"environment": {"type": "ctf"}, "predicates": [{"name": "a", "feature": "f", "threshold": 1},
                  {"name": "b", "feature": "g", "threshold": 1}]})"
            << "exp.json: environment.map: missing required field";
        QTest::newRow("no environment")
            << R"({"predicates": [{"name": "a", "feature": "f", "threshold": 1}, {"name": "b", "feature": "g", "threshold": 1}]})"
            << "exp.json: environment: missing required field";
        QTest::newRow("predicates not an array")
            << R"({"environment": {"map": "m"}, "predicates": {}})"
            << "exp.json: predicates: expected an array, got an object";
        QTest::newRow("seven predicates")
            << R"({"environment": {"map": "m"}, "predicates": [
                  {"name": "a", "feature": "f", "threshold": 1}, {"name": "b", "feature": "f", "threshold": 1},
                  {"name": "c", "feature": "f", "threshold": 1}, {"name": "d", "feature": "f", "threshold": 1},
                  {"name": "e", "feature": "f", "threshold": 1}, {"name": "g", "feature": "f", "threshold": 1},
                  {"name": "h", "feature": "f", "threshold": 1}]})"
            << "exp.json: predicates: at most 6 predicates are supported, got 7";
        QTest::newRow("hidden not an array")
            << with(R"("learner": {"ppo": {"hidden": 64}})")
            << "exp.json: learner.ppo.hidden: expected a non-empty array of layer sizes";
        QTest::newRow("red policy")
            << R"({"environment": {"map": "m", "red_policy": "chase"}, "predicates": [
                  {"name": "a", "feature": "f", "threshold": 1}, {"name": "b", "feature": "g", "threshold": 1}]})"
            << "exp.json: environment.red_policy: unknown red policy 'chase' (known: patrol, "
               "capture, none)";
        QTest::newRow("input features")
            << with(R"("learner": {"ppo": {"features": "pixels"}})")
            << "exp.json: learner.ppo.features: unknown input features 'pixels' (known: "
               "observation, cells)";
        QTest::newRow("cells outside capture-the-flag")
            << R"x({"environment": {"type": "parking"}, "predicates": [
                  {"name": "a", "feature": "d_ego_goal", "threshold": 1},
                  {"name": "b", "feature": "d_ego_wall", "threshold": 4}],
                  "target": {"spec": "F(a) & G(!b)", "learner": {"ppo": {"features": "cells"}}}})x"
            << "exp.json: target.learner.ppo.features: parking has no input features 'cells' "
               "(known: observation)";
        QTest::newRow("reward kind")
            << with(R"("reward": {"kind": "shaped"})") << "exp.json: reward.kind:";
        QTest::newRow("trap penalty")
            << with(R"("reward": {"trap_penalty": -1})")
            << "exp.json: reward.trap_penalty: value -1 is outside [0, 1e+09]";
        QTest::newRow("end penalty negative")
            << with(R"("reward": {"end_penalty": -2})")
            << "exp.json: reward.end_penalty: value -2 is outside [0, 1e+09]";
        QTest::newRow("end penalty on capture-the-flag")
            << with(R"("reward": {"end_penalty": 2})")
            << "exp.json: reward.end_penalty: simulator environments only, not ctf's exact "
               "model";
        QTest::newRow("start distribution") << with(R"("search": {"start_distribution": "x"})")
                                            << "exp.json: search.start_distribution: unknown start "
                                               "distribution 'x' (known: bit-vectors, classes)";
        QTest::newRow("unknown field")
            << with(R"("serch": {})") << "exp.json: serch: unknown field";
        QTest::newRow("unknown nested") << with(R"("learner": {"temprature": 1})")
                                        << "exp.json: learner.temprature: unknown field";
        QTest::newRow("range") << with(R"("learner": {"gamma": 1.5})")
                               << "learner.gamma: value 1.5 is outside [0, 1)";
        QTest::newRow("learner type")
            << with(R"("learner": {"type": "dqn"})")
            << "learner.type: unknown learner 'dqn' (known: soft-vi, ppo, sac)";
        QTest::newRow("ppo field") << with(R"("learner": {"type": "ppo", "ppo": {"epocs": 3}})")
                                   << "exp.json: learner.ppo.epocs: unknown field";
        QTest::newRow("ppo layers")
            << with(R"("learner": {"ppo": {"hidden": [64, 0]}})")
            << "learner.ppo.hidden: layer sizes must be integers in [1, 4096]";
        QTest::newRow("ppo activation") << with(R"("learner": {"ppo": {"activation": "gelu"}})")
                                        << "learner.ppo.activation: unknown activation 'gelu'";
        QTest::newRow("sac range") << with(R"("learner": {"sac": {"tau": 0}})")
                                   << "learner.sac.tau: value 0 is outside (0, 1]";
        QTest::newRow("strategy") << with(R"("search": {"strategy": "race"})")
                                  << "search.strategy: unknown strategy 'race' (known: paper, "
                                     "exhaustive, auto, racing)";
        QTest::newRow("racing rounds") << with(R"("search": {"racing_rounds": 0})")
                                       << "search.racing_rounds: value 0 is outside [1, 10]";
        QTest::newRow("racing rounds word")
            << with(R"("search": {"racing_rounds": "many"})")
            << "search.racing_rounds: expected \"auto\" or a number of rounds from 1 to 10, got "
               "\"many\"";
        QTest::newRow("semifinal replicates")
            << with(R"("search": {"semifinal_replicates": 0})")
            << "search.semifinal_replicates: value 0 is outside [1, 10]";
        QTest::newRow("replicated rounds")
            << with(R"("search": {"replicated_rounds": 11})")
            << "search.replicated_rounds: value 11 is outside [1, 10]";
        QTest::newRow("max replicates") << with(R"("learner": {"max_replicates": 0})")
                                        << "learner.max_replicates: value 0 is outside [1, 100]";
        QTest::newRow("budget") << with(R"("search": {"budget_seconds": 0})")
                                << "search.budget_seconds: must be a positive number of seconds";
        QTest::newRow("confirmations") << with(R"("search": {"confirmations": 0})")
                                       << "search.confirmations: value 0 is outside";
        QTest::newRow("fidelity") << with(R"("evaluation": {"fidelity": "yes"})")
                                  << "evaluation.fidelity: expected";
        QTest::newRow("states") << with(R"("evaluation": {"states": "visited"})")
                                << "unknown state set 'visited' (known: all, candidate-non-trap, "
                                   "both-non-trap, target-visits)";
        QTest::newRow("env type")
            << R"({"environment": {"type": "mars", "map": "x"}, "predicates": []})"
            << "environment.type: unknown environment type 'mars' (known: ctf, parking, "
               "navigation, finite-mdp, plugin, python)";
        const auto parking = [](const char* settings) {
            return R"({"environment": {"type": "parking", "settings": )" + QString(settings) +
                   R"(}, "predicates": []})";
        };
        QTest::newRow("parking settings")
            << parking(R"({"spot": {}})")
            << "exp.json: environment.settings: parking: spot: unknown setting (known: spots, "
               "goal_spot, walls, start, other_car)";
        QTest::newRow("parking spots not an object")
            << parking(R"({"spots": 3})")
            << "exp.json: environment.settings: parking: spots: expected an object, got 3";
        QTest::newRow("parking spot width")
            << parking(R"({"spots": {"width": -1}})")
            << "exp.json: environment.settings: parking: spots.width: must be positive (m), got -1";
        QTest::newRow("parking wall type")
            << parking(R"({"walls": {"x": "far"}})")
            << "exp.json: environment.settings: parking: walls.x: expected a number, got \"far\"";
        QTest::newRow("parking start outside the walls")
            << parking(R"({"start": {"x": [-40, 0]}})")
            << "exp.json: environment.settings: parking: start.x: must lie inside the walls (|x| "
               "< 34.5, their inner faces), got [-40, 0]";
        QTest::newRow("parking goal spot")
            << parking(R"({"goal_spot": 28})")
            << "exp.json: environment.settings: parking: goal_spot: expected null (a uniform spot "
               "every episode) or a spot index from 0 to 27, got 28";
        QTest::newRow("parking other car")
            << parking(R"({"other_car": {"starts": [{"x": 1, "y": 2}]}})")
            << "exp.json: environment.settings: parking: other_car.starts[0]: give x, y and "
               "heading";
        QTest::newRow("map for parking")
            << R"({"environment": {"type": "parking", "map": "x"}, "predicates": []})"
            << "environment.map: unknown field";
        QTest::newRow("continuous kl") << with(R"("evaluation": {"continuous_kl": "tanh"})")
                                       << "evaluation.continuous_kl: unknown continuous KL 'tanh' "
                                          "(known: clipped, pre-clip)";
        QTest::newRow("keep replicate")
            << with(R"("learner": {"type": "ppo", "keep_replicate": "best"})")
            << "learner.keep_replicate: unknown choice 'best' (known: most-entropic, best-return, "
               "best-utility)";
        QTest::newRow("candidate seeds")
            << with(R"("learner": {"type": "ppo", "candidate_seeds": "same"})")
            << "learner.candidate_seeds: unknown choice 'same' (known: per-formula, shared)";
        QTest::newRow("kernels") << with(R"("learner": {"kernels": "avx512"})")
                                 << "learner.kernels: unknown choice 'avx512' (known: vectorised, "
                                    "scalar)";
        QTest::newRow("warm start")
            << with(R"("learner": {"warm_start": "yes"})") << "learner.warm_start:";
        QTest::newRow("samples range")
            << with(R"("evaluation": {"samples": 0})") << "evaluation.samples: value 0 is outside";
        QTest::newRow("both targets")
            << with(R"x("target": {"policy": "a.pt", "spec": "F(a) & G(b)"})x")
            << "target: give either 'policy' or 'spec'";
        QTest::newRow("kl") << with(R"("evaluation": {"kl": "sideways"})")
                            << "evaluation.kl: unknown KL direction";
        QTest::newRow("missing predicates") << R"({"environment": {"type": "ctf", "map": "m"}})"
                                            << "exp.json: predicates: missing required field";
        QTest::newRow("duplicate predicate")
            << R"({"environment": {"map": "m"}, "predicates": [{"name": "a", "feature": "f", "threshold": 1},
                  {"name": "a", "feature": "g", "threshold": 1}]})"
            << "predicates[1].name: predicate 'a' is defined twice";
        QTest::newRow("bad predicate name")
            << R"({"environment": {"map": "m"}, "predicates": [{"name": "F", "feature": "f", "threshold": 1},
                  {"name": "b", "feature": "g", "threshold": 1}]})"
            << "predicates[0].name: 'F' is not an identifier";
        QTest::newRow("threshold missing")
            << R"({"environment": {"map": "m"}, "predicates": [{"name": "a", "feature": "f"},
                  {"name": "b", "feature": "g", "threshold": 1}]})"
            << "predicates[0].threshold: missing required field";
        QTest::newRow("unknown comparison")
            << R"({"environment": {"map": "m"}, "predicates": [{"name": "a", "feature": "f", "threshold": 1},
                  {"name": "b", "feature": "g", "threshold": 1, "comparison": ">="}]})"
            << "exp.json: predicates[1].comparison: unknown comparison '>=' (known: <, >)";
        QTest::newRow("comparison not a string")
            << R"({"environment": {"map": "m"}, "predicates": [{"name": "a", "feature": "f", "threshold": 1,
                  "comparison": 1}, {"name": "b", "feature": "g", "threshold": 1}]})"
            << "exp.json: predicates[0].comparison: expected a string, got an integer";
        QTest::newRow("invalid json") << "{\n  \"name\": \"x\",\n  \"environment\": {,\n}"
                                      << "exp.json:3:19: invalid JSON";
        // Found by tests/fuzz/fuzz_experiment: was an uncaught json::out_of_range.
        QTest::newRow("number overflow")
            << R"({"name": "x", "environment": {"max_steps": 4583e8424}})"
            << "exp.json: invalid JSON (a number is too large";
        QTest::newRow("not an object") << "[1, 2]"
                                       << "exp.json: expected an object, got an array";
    }

    void badInputNamesFileAndField()
    {
        QFETCH(QString, text);
        QFETCH(QString, expected);
        const QString message = errorOf(text.toStdString());
        QVERIFY2(message.contains(expected), qPrintable(message));
        QVERIFY(!message.contains('\n'));
    }

    void missingFile()
    {
        QVERIFY_THROWS_EXCEPTION(InputError, loadExperiment("/nonexistent/exp.json"));
    }

    void notRegularFilesAreRefusedUnread_data()
    {
        testing::addSpecialFileRows(m_dir, "experiment", ".json");
    }

    void notRegularFilesAreRefusedUnread()
    {
        QFETCH(QString, path);
        QFETCH(QString, message);
        try {
            loadExperiment(path.toStdString());
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            QCOMPARE(QString::fromStdString(e.what()), message);
        }
    }

    void byteSizes()
    {
        QCOMPARE(parseByteSize("512", "x"), std::uint64_t(512));
        QCOMPARE(parseByteSize("1K", "x"), std::uint64_t(1024));
        QCOMPARE(parseByteSize("1.5M", "x"), std::uint64_t(1536) << 10);
        QCOMPARE(parseByteSize("8G", "x"), std::uint64_t(8) << 30);
        QCOMPARE(parseByteSize("8GiB", "x"), std::uint64_t(8) << 30);
        QCOMPARE(parseByteSize("2t", "x"), std::uint64_t(2) << 40);
        for (const char* bad : {"", "G", "-1G", "0", "8X", "8 G", "nan", "1e30"})
            QVERIFY_THROWS_EXCEPTION(InputError, parseByteSize(bad, "x"));
        try {
            parseByteSize("lots", "--memory-limit");
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            QCOMPARE(std::string(e.what()), std::string("--memory-limit: 'lots' is not a size "
                                                        "(bytes with an optional K, M, G or T "
                                                        "suffix, e.g. 8G)"));
        }
        QCOMPARE(formatBytes(800), std::string("800 B"));
        QCOMPARE(formatBytes(1.5 * 1024 * 1024), std::string("1.5 MiB"));
        QCOMPARE(formatBytes(61.0 * (1 << 30)), std::string("61 GiB"));
    }

    void memoryLimitComesFromTheEnvironment()
    {
        setMemoryLimit(0);
        qputenv("LTLENS_MEMORY_LIMIT", "3M");
        QCOMPARE(memoryLimit(), std::uint64_t(3) << 20);
        qputenv("LTLENS_MEMORY_LIMIT", "three");
        QVERIFY_THROWS_EXCEPTION(InputError, memoryLimit());
        setMemoryLimit(std::uint64_t(5) << 20); // the front end's option wins
        QCOMPARE(memoryLimit(), std::uint64_t(5) << 20);
        setMemoryLimit(0);
        qunsetenv("LTLENS_MEMORY_LIMIT");
        QCOMPARE(memoryLimit(), kDefaultMemoryLimit);
    }

    // The capture-the-flag model grows as 2 F^2: a 176 x 176 map of 30,976 free cells passes
    // any cell count an int index allows, but not the memory.
    void memoryEstimates()
    {
        const double board = search::ctfModelBytes(30976, 4, 5);
        QVERIFY2(board > 100.0 * (1 << 30), qPrintable(QString::number(board)));
        // The paper's 10 x 10 board (about 90 free cells) is small.
        QVERIFY(search::ctfModelBytes(90, 4, 5) < 10.0 * (1 << 20));
        learn::PpoConfig deep;
        deep.hidden.assign(1000, 4096);
        const double ppo = search::ppoBytes(deep, 5, 5, true);
        // 2 networks x 1000 layers x 4096^2 weights x 4 bytes x (weights, gradients, 2 moments)
        QVERIFY(ppo > 2.0 * 1000 * 4096.0 * 4096 * 4 * 4);
        QVERIFY(search::ppoBytes(learn::PpoConfig{}, 5, 5, true) < 50.0 * (1 << 20));
        learn::SacConfig sac;
        sac.bufferSize = 100'000'000;
        sac.steps = 100'000'000;
        QVERIFY(search::sacBytes(sac, 19, 2) > 1e8 * (2 * 19 + 2) * 4);
    }

    void memoryRefusalsNameTheField_data()
    {
        QTest::addColumn<QString>("environment");
        QTest::addColumn<QStringList>("settings");
        QTest::addColumn<QString>("message");
        QTest::newRow("ppo hidden")
            << "ctf" << QStringList{"learner.type=ppo", "learner.ppo.hidden=[4096,4096,4096]"}
            << QString("exp.json: learner.ppo.hidden: PPO training (mostly its networks) needs "
                       "about 1.4 GiB; the memory limit is 1.0 MiB (set LTLENS_MEMORY_LIMIT or "
                       "--memory-limit)");
        QTest::newRow("sac buffer")
            << "parking"
            << QStringList{"learner.type=sac", "learner.sac.buffer_size=100000000",
                           "learner.sac.steps=100000000"}
            << QString("exp.json: learner.sac.buffer_size: SAC training (mostly its replay "
                       "buffer) needs about");
        QTest::newRow("target learner")
            << "ctf"
            << QStringList{"target.spec=F(a) & G(b)", "target.learner={\"type\": \"ppo\", "
                                                      "\"ppo\": {\"envs\": 1024, "
                                                      "\"rollout_steps\": 100000}}"}
            << QString("exp.json: target.learner.ppo.rollout_steps: PPO training (mostly its "
                       "rollout buffers, envs x rollout_steps) needs about");
        QTest::newRow("evaluation samples")
            << "navigation" << QStringList{"evaluation.samples=1000000"}
            << QString("exp.json: evaluation.samples: the evaluation's sample of states needs");
    }

    void memoryRefusalsNameTheField()
    {
        QFETCH(QString, environment);
        QFETCH(QStringList, settings);
        QFETCH(QString, message);
        std::vector<std::string> overrides;
        for (const auto& s : settings)
            overrides.push_back(s.toStdString());
        nlohmann::json minimal = nlohmann::json::parse(kMinimal);
        if (environment != "ctf") { // parking and navigation have no map, and other features
            minimal["environment"] = {{"type", environment.toStdString()}};
            const bool parking = environment == "parking";
            minimal["predicates"][0]["feature"] = parking ? "d_ego_goal" : "d_robot_goal";
            minimal["predicates"][1]["feature"] = parking ? "d_ego_wall" : "d_robot_hazards";
        }
        const Experiment ex = parseExperiment(minimal.dump(), "exp.json", overrides);
        setMemoryLimit(std::uint64_t(1) << 20);
        try {
            search::requireRunMemory(ex);
            setMemoryLimit(0);
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            setMemoryLimit(0);
            const QString what = QString::fromStdString(e.what());
            QVERIFY2(what.startsWith(message), qPrintable(what));
            QVERIFY(!what.contains('\n'));
        }
    }

    // The default limit must let every bundled experiment run.
    void bundledExperimentsFitTheDefaultLimit()
    {
        setMemoryLimit(0);
        qunsetenv("LTLENS_MEMORY_LIMIT");
        const QDir dir(LTLENS_SOURCE_DIR "/resources/experiments");
        const QStringList files = dir.entryList({"*.json"}, QDir::Files);
        QVERIFY(files.size() >= 4);
        for (const QString& name : files) {
            const Experiment ex = loadExperiment(dir.filePath(name).toStdString());
            try {
                if (ex.environment.exact())
                    search::requireCtfRunMemory(
                        ex,
                        env::ctf::Map::load(env::ctf::ctfEnvironment(ex.environment).mapFile()));
                else
                    search::requireRunMemory(ex);
            } catch (const InputError& e) {
                QFAIL(qPrintable(name + ": " + e.what()));
            }
        }
    }

private:
    QTemporaryDir m_dir;
};

QTEST_APPLESS_MAIN(TestExperiment)
#include "tst_experiment.moc"
