// Environment plugins: finding and loading them, what an experiment gets from them, every bad
// plugin and bad setting as one line naming the file, and a plugin that throws mid-run.
#include "env/registry.h"
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "logic/space.h"
#include "policy/policy_file.h"
#include "search/rollout_evaluator.h"
#include "search/run_setup.h"
#include "store/run_store.h"
#include "support/run_cli.h"
#include "support/stored_evaluations.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include <ltlens/environment.h>

using namespace ltlens;
using nlohmann::json;

namespace {

const std::string kPointMass = LTLENS_TEST_POINT_MASS;
const std::string kNoEntry = LTLENS_TEST_NO_ENTRY;
const std::string kOtherSdk = LTLENS_TEST_OTHER_SDK;
const std::string kFaulty = LTLENS_TEST_FAULTY;
const std::string kChain = LTLENS_TEST_CHAIN;

json chainExperiment(const json& target)
{
    return {{"name", "chain"},
            {"environment", {{"type", "plugin"}, {"plugin", kChain}}},
            {"predicates",
             {{{"name", "psi_goal"}, {"feature", "d_goal"}, {"threshold", 0.5}},
              {{"name", "psi_pit"}, {"feature", "d_pit"}, {"threshold", 0.5}},
              {{"name", "psi_near"}, {"feature", "d_pit"}, {"threshold", 1.5}}}},
            {"target", target}};
}

json pointMassExperiment(const std::string& plugin, const json& settings = json::object())
{
    json e = {
        {"name", "pm"},
        {"environment", {{"type", "plugin"}, {"plugin", plugin}}},
        {"predicates",
         {{{"name", "psi_goal"}, {"feature", "d_goal"}, {"threshold", 0.2}},
          {{"name", "psi_obs"}, {"feature", "d_obstacle"}, {"threshold", 0.0}}}},
        {"target", {{"spec", "F(psi_goal) & G(!psi_obs)"}}},
        {"learner",
         {{"type", "ppo"},
          {"ppo",
           {{"steps", 2048},
            {"envs", 4},
            {"rollout_steps", 128},
            {"minibatch", 256},
            {"epochs", 2}}}}},
        {"evaluation", {{"samples", 200}, {"episodes", 8}, {"states", "candidate-non-trap"}}}};
    if (!settings.empty())
        e["environment"]["settings"] = settings;
    return e;
}

QString errorOf(const json& experiment, const std::string& file = "exp.json")
{
    try {
        parseExperiment(experiment.dump(), file);
    } catch (const InputError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

} // namespace

class TestPlugins : public QObject {
    Q_OBJECT
private slots:
    // A plugin that gives a finite model takes the exact path: every state, soft value
    // iteration per candidate, and the target's formula ranks first.
    void aFinitePluginIsSolvedExactly()
    {
        const Experiment ex = parseExperiment(
            chainExperiment({{"spec", "F(psi_goal) & G(!psi_pit)"}}).dump(), "chain.json");
        QVERIFY(ex.environment.exact());
        QVERIFY(ex.environment.finite);
        const search::RunSetup setup = search::prepareRun(ex);
        QCOMPARE(setup.stateCount, 8);
        QVERIFY(!setup.sampled);
        QCOMPARE(setup.views->describeState(3), std::string("cell 3"));
        QCOMPARE(setup.views->actionNames(), (std::vector<std::string>{"left", "stay", "right"}));
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        std::vector<search::CandidateEvaluation> ranked;
        for (const auto& c : space.classes())
            ranked.push_back(setup.evaluator->evaluate(c.canonical));
        std::sort(ranked.begin(), ranked.end(),
                  [](const auto& a, const auto& b) { return a.wkl < b.wkl; });
        // The target's formula is among the best, with its exact twins (formulas that differ only
        // where the agent never is: psi_near at the goal).
        const auto target = logic::parseExplanation(*ex.target.spec, ex.predicates);
        const auto own = setup.evaluator->evaluate(target);
        QVERIFY(ranked.front().wkl < 1e-9);
        QVERIFY(std::abs(own.wkl - ranked.front().wkl) < 1e-12);
        QVERIFY(own.goalProbability > 0.5);
        QVERIFY(std::abs(ranked.back().wkl - own.wkl) > 1e-3); // and the others are not
        // Exact: evaluating again gives the same numbers to the last bit.
        QCOMPARE(setup.evaluator->evaluate(target).wkl, own.wkl);
        // RL learners have no task on a finite model of a plugin.
        QVERIFY(errorOf(chainExperiment({{"spec", "F(psi_goal) & G(!psi_pit)"},
                                         {"learner", {{"type", "ppo"}}}}))
                    .isEmpty());
        try {
            search::prepareRun(
                parseExperiment(chainExperiment({{"spec", "F(psi_goal) & G(!psi_pit)"},
                                                 {"learner", {{"type", "ppo"}}}})
                                    .dump(),
                                "chain.json"));
            QFAIL("an RL target was trained on a finite model");
        } catch (const InputError& e) {
            QVERIFY2(QString(e.what()).contains("solved by soft-vi, not ppo"), e.what());
        }
    }

    void aFinitePluginRunsFromTheCli()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("chain.json");
        QFile f(file);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(QByteArray::fromStdString(
            chainExperiment({{"spec", "F(psi_goal) & G(!psi_pit)"}}).dump()));
        f.close();
        const auto r = testing::runCli(
            {"exhaustive", file, "--out", dir.filePath("out"), "--quiet", "--no-store"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.out.contains("best: F(psi_goal") && r.out.contains("& G(!psi_pit)\n"),
                 qPrintable(r.out));
        QVERIFY2(r.out.contains("wkl: 0.000e+00"), qPrintable(r.out));
        // train-target writes a table policy, read back by state index (not through the
        // plugin's observation) and found again by the search.
        const auto train =
            testing::runCli({"train-target", file, "--spec", "F(psi_goal) & G(!psi_pit)", "--set",
                             "learner.temperature=0.01", "--out", dir.filePath("t.ltp")});
        QVERIFY2(train.code == 0, qPrintable(train.err));
        QVERIFY2(train.out.contains("P(goal) "), qPrintable(train.out));
        const auto search = testing::runCli({"exhaustive", file, "--policy", dir.filePath("t.ltp"),
                                             "--set", "search.unused_predicates=true", "--out",
                                             dir.filePath("out2"), "--quiet", "--no-store"});
        QVERIFY2(search.code == 0, qPrintable(search.err));
        QVERIFY2(search.out.contains("target: F(psi_goal") && search.out.contains("(found)"),
                 qPrintable(search.out));
        const auto rl =
            testing::runCli({"train-target", file, "--spec", "F(psi_goal) & G(!psi_pit)", "--set",
                             "learner.type=ppo", "--out", dir.filePath("t2.ltp")});
        QCOMPARE(rl.code, 2);
        QVERIFY2(
            rl.err.contains("learner.type: chain's finite model is solved by soft-vi, not ppo"),
            qPrintable(rl.err));
    }

    void initTestCase() { QVERIFY(m_dir.isValid()); }

    void aPluginIsAnEnvironment()
    {
        const Experiment ex = parseExperiment(pointMassExperiment(kPointMass).dump(), "exp.json");
        QCOMPARE(ex.environment.type, std::string("plugin"));
        QCOMPARE(ex.environment.name(), std::string("point-mass"));
        QVERIFY(!ex.environment.exact());
        QCOMPARE(ex.environment.pluginHash.size(), size_t(64));
        QCOMPARE(ex.environment.maxSteps, 100);
        const auto& env = *ex.environment.simulator;
        QCOMPARE(env.observationSize(), 10); // 6 + 2 per obstacle
        QCOMPARE(env.features().size(), size_t(4));
        QVERIFY(!env.actionSpace().discrete());
        // Settings come back with their defaults; toJson writes them, and reads back the same.
        const json settings = json::parse(ex.environment.settingsJson);
        QCOMPARE(settings.at("obstacles").size(), size_t(2));
        const json written = toJson(ex);
        QCOMPARE(written.at("environment").at("plugin").get<std::string>(), kPointMass);
        QCOMPARE(written.at("environment").at("settings"), settings);
        const Experiment again = parseExperiment(written.dump(), "exp.json");
        QCOMPARE(again.environment.settingsJson, ex.environment.settingsJson);

        // Settings are the plugin's: one obstacle gives a smaller observation.
        const json one = {{"obstacles", {{{"x", 0.0}, {"y", 0.0}, {"radius", 0.3}}}}};
        const Experiment smaller =
            parseExperiment(pointMassExperiment(kPointMass, one).dump(), "e");
        QCOMPARE(smaller.environment.simulator->observationSize(), 8);
    }

    void pluginsAreFoundRelativeOrAlongThePluginPath()
    {
        const auto folder = std::filesystem::path(m_dir.path().toStdString());
        std::filesystem::create_directories(folder / "sub");
        std::filesystem::copy_file(kPointMass, folder / "sub" / "libpm.so",
                                   std::filesystem::copy_options::overwrite_existing);
        const auto file = folder / "exp.json";
        // Relative to the experiment file's folder.
        Experiment ex = parseExperiment(pointMassExperiment("sub/libpm.so").dump(), file);
        QCOMPARE(ex.environment.plugin, (folder / "sub" / "libpm.so").lexically_normal());
        // A bare name along LTLENS_PLUGIN_PATH.
        qputenv("LTLENS_PLUGIN_PATH",
                QByteArray("/nonexistent:") + QByteArray::fromStdString((folder / "sub").string()));
        ex = parseExperiment(pointMassExperiment("libpm.so").dump(), file);
        QCOMPARE(ex.environment.plugin.filename().string(), std::string("libpm.so"));
        qunsetenv("LTLENS_PLUGIN_PATH");
        QCOMPARE(errorOf(pointMassExperiment("libpm.so"), file.string()),
                 QString::fromStdString(file.string() +
                                        ": environment.plugin: plugin 'libpm.so' not found "
                                        "(LTLENS_PLUGIN_PATH: unset; nor next to the experiment)"));
    }

    void badPluginsAreNamed_data()
    {
        QTest::addColumn<QString>("plugin");
        QTest::addColumn<QString>("settings");
        QTest::addColumn<QString>("feature");
        QTest::addColumn<QString>("expected");
        const QString pm = QString::fromStdString(kPointMass);
        const QString text = m_dir.filePath("libtext.so");
        QTest::newRow("not found") << "/nonexistent/libx.so"
                                   << "{}"
                                   << "d_goal"
                                   << "exp.json: environment.plugin: plugin /nonexistent/libx.so "
                                      "not found";
        QTest::newRow("not a library") << text << "{}"
                                       << "d_goal" << text + ": not a loadable shared library (";
        QTest::newRow("no entry point")
            << QString::fromStdString(kNoEntry) << "{}"
            << "d_goal"
            << QString::fromStdString(kNoEntry) + ": no entry point ltlens_environment_plugin";
        QTest::newRow("other SDK")
            << QString::fromStdString(kOtherSdk) << "{}"
            << "d_goal"
            << QString::fromStdString(kOtherSdk) + ": built for ltlens SDK version 3, this ltlens "
                                                   "has version 2 (rebuild the plugin)";
        QTest::newRow("rejected setting")
            << pm << R"({"goal": {"radius": -1}})"
            << "d_goal"
            << "exp.json: environment.settings: point-mass: goal.radius: must be positive, got "
               "-1.000000";
        QTest::newRow("unknown setting")
            << pm << R"({"gaol": {}})"
            << "d_goal"
            << "exp.json: environment.settings: point-mass: gaol: unknown setting (known: goal, "
               "obstacles, start, max_steps, dt, acceleration, damping)";
        QTest::newRow("wrong type") << pm << R"({"max_steps": "many"})"
                                    << "d_goal"
                                    << "exp.json: environment.settings: point-mass: max_steps: "
                                       "expected number, got \"many\"";
        QTest::newRow("settings not an object")
            << pm << "[1]"
            << "d_goal"
            << "exp.json: environment.settings: expected an object, got an array";
        QTest::newRow("unknown feature")
            << pm << "{}"
            << "d_nope"
            << "exp.json: predicates[0].feature: unknown feature 'd_nope' for point-mass (known: "
               "d_goal, d_obstacle, speed, d_wall)";
    }

    void badPluginsAreNamed()
    {
        QFETCH(QString, plugin);
        QFETCH(QString, settings);
        QFETCH(QString, feature);
        QFETCH(QString, expected);
        QFile text(m_dir.filePath("libtext.so"));
        QVERIFY(text.open(QIODevice::WriteOnly));
        text.write("not an ELF file\n");
        text.close();
        json e = pointMassExperiment(plugin.toStdString());
        e["environment"]["settings"] = json::parse(settings.toStdString());
        e["predicates"][0]["feature"] = feature.toStdString();
        const QString message = errorOf(e);
        QVERIFY2(message.startsWith(expected), qPrintable(message));
        QVERIFY(!message.contains('\n'));

        // The command line: exit code 2 and the same line.
        const QString file = m_dir.filePath("bad.json");
        QFile out(file);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(QByteArray::fromStdString(e.dump()));
        out.close();
        const auto r = testing::runCli({"evaluate", file, "--spec", "F(psi_goal) & G(!psi_obs)"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(QString(expected).replace("exp.json", file)), qPrintable(r.err));
    }

    void aPolicyOfAnotherEnvironmentIsRefused()
    {
        const Experiment ex = parseExperiment(pointMassExperiment(kPointMass).dump(), "exp.json");
        policy::trustAllPolicyCode(true); // the shipped parking target is TorchScript
        const std::filesystem::path parking =
            LTLENS_SOURCE_DIR "/resources/policies/parking_target.pt";
        try {
            search::prepareRun(ex, parking);
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            const QString what = QString::fromStdString(e.what());
            QVERIFY2(what.startsWith(QString::fromStdString(parking.string())) &&
                         what.contains("parking") && what.contains("point-mass"),
                     qPrintable(what));
        }
        policy::trustAllPolicyCode(false);

        // A point-mass policy for two obstacles does not fit a layout with one.
        const auto trained =
            search::trainRlPolicy(search::productTaskOf(ex, std::nullopt), ex.learner, 1);
        const std::string file = m_dir.filePath("pm.ltp").toStdString();
        trained.network->save(file);
        const json one = {{"obstacles", {{{"x", 0.0}, {"y", 0.0}, {"radius", 0.3}}}}};
        const Experiment smaller =
            parseExperiment(pointMassExperiment(kPointMass, one).dump(), "exp.json");
        try {
            search::prepareRun(smaller, file);
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            const QString what = QString::fromStdString(e.what());
            QVERIFY2(what.startsWith(QString::fromStdString(file)) && what.contains("10") &&
                         what.contains("8"),
                     qPrintable(what));
        }
    }

    void aPluginRunsTheWholeMethod()
    {
        const Experiment ex = parseExperiment(pointMassExperiment(kPointMass).dump(), "exp.json");
        const auto setup = search::prepareRun(ex); // trains the target for its spec
        QVERIFY(setup.sampled);
        QCOMPARE(setup.sampled->sampleSize(), 200);
        QCOMPARE(setup.sampled->actionNames(), (std::vector<std::string>{"push x", "push y"}));
        QVERIFY(QString::fromStdString(setup.sampled->describeState(0)).startsWith("mass ("));
        QVERIFY(!setup.sampled->sceneOfState(0).shapes.empty());
        const auto spec = logic::parseExplanation("F(psi_goal) & G(!psi_obs)", ex.predicates);
        const auto a = setup.evaluator->evaluate(spec);
        QVERIFY(std::isfinite(a.wkl) && a.wkl >= 0.0 && a.evaluatedStates > 0);
        const auto b = setup.evaluator->evaluate(spec);
        QCOMPARE(b.wkl, a.wkl); // seeds come from the candidate
    }

    void thePluginsContentAndSettingsKeyTheStore()
    {
        const Experiment ex = parseExperiment(pointMassExperiment(kPointMass).dump(), "exp.json");
        const auto key = store::evaluationContext(ex, std::nullopt).contextHash;
        Experiment rebuilt = ex;
        rebuilt.environment.pluginHash = std::string(64, '0');
        QVERIFY(store::evaluationContext(rebuilt, std::nullopt).contextHash != key);
        const json other = {{"max_steps", 50}};
        const Experiment shorter =
            parseExperiment(pointMassExperiment(kPointMass, other).dump(), "exp.json");
        QVERIFY(store::evaluationContext(shorter, std::nullopt).contextHash != key);
        // Where the plugin lies does not matter, only what it is.
        const auto copy = std::filesystem::path(m_dir.path().toStdString()) / "libcopy.so";
        std::filesystem::copy_file(kPointMass, copy,
                                   std::filesystem::copy_options::overwrite_existing);
        const Experiment moved = parseExperiment(pointMassExperiment(copy.string()).dump(), "e");
        QCOMPARE(store::evaluationContext(moved, std::nullopt).contextHash, key);
    }

    void aThrowingPluginNamesItselfAndTheCandidate()
    {
        json e = pointMassExperiment(kFaulty);
        e["predicates"] = {{{"name", "psi_right"}, {"feature", "x"}, {"threshold", 0.5}},
                           {{"name", "psi_far"}, {"feature", "distance"}, {"threshold", 1.5}},
                           {{"name", "psi_left"}, {"feature", "x"}, {"threshold", -0.5}}};
        e["target"] = {{"spec", "F(psi_right) & G(psi_far)"}};
        // Past the target's training (2,048 steps) and sampling, and a few candidates (about
        // 2,400 steps each).
        e["environment"]["settings"] = {{"throw_after", 8000}};
        e["search"] = {{"starts", 4}, {"max_steps", 6}, {"seed", 1}};
        const QString file = m_dir.filePath("faulty.json");
        QFile out(file);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(QByteArray::fromStdString(e.dump()));
        out.close();
        const QString store = m_dir.filePath("faulty.db");
        const auto r = testing::runCli({"search", file, "--threads", "1", "--store", store, "--out",
                                        m_dir.filePath("faulty-out"), "--quiet"});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(QString::fromStdString(kFaulty) +
                                ": environment faulty failed on candidate F(") &&
                     r.err.contains(": the simulator broke at step 8001"),
                 qPrintable(r.err));
        // Every evaluation finished before the failure is kept.
        const int evaluations = testing::storedEvaluations(store);
        QVERIFY2(evaluations > 0, qPrintable(QString::number(evaluations)));
    }

private:
    QTemporaryDir m_dir;
};

QTEST_GUILESS_MAIN(TestPlugins)
#include "tst_plugins.moc"
