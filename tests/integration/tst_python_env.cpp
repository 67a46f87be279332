// Python environments: a Gymnasium-style class read by duck typing, its hosts (one per thread),
// replayed states, the store key, and every way the user's code can fail, as one line naming the
// module, the method and the exception, with the traceback in the log.
#include "experiment/experiment.h"
#include "search/run_setup.h"
#include "store/run_store.h"
#include "support/run_cli.h"
#include "support/stored_evaluations.h"
#include "support/walk_experiment.h"
#include "util/errors.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include <ltlens/environment.h>

using namespace ltlens;
using nlohmann::json;

namespace {

using testing::kPythonEnvs;
using testing::walkExperiment;

bool writeExperiment(const QString& file, const json& experiment)
{
    QFile out(file);
    return out.open(QIODevice::WriteOnly) &&
           out.write(QByteArray::fromStdString(experiment.dump())) >= 0;
}

QString errorOf(const json& experiment)
{
    try {
        parseExperiment(experiment.dump(), "walk.json");
    } catch (const InputError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

// Steps a fresh simulator of `cls` until it throws; the message, or empty.
QString stepError(const std::string& cls, int failAfter)
{
    const Experiment ex =
        parseExperiment(walkExperiment(cls, {{"fail_after", failAfter}}).dump(), "walk.json");
    auto sim = ex.environment.simulator->makeSimulator();
    std::mt19937_64 rng(1);
    sim->reset(rng);
    const float action[1] = {2.0f};
    try {
        for (int k = 0; k < failAfter + 2; ++k)
            sim->step(action, rng);
    } catch (const InputError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

} // namespace

class TestPythonEnv : public QObject {
    Q_OBJECT
private slots:
    void initTestCase()
    {
        QVERIFY(m_dir.isValid());
        qputenv("LTLENS_LOG_DIR", m_dir.filePath("log").toUtf8());
    }

    void aPythonClassIsAnEnvironment()
    {
        const Experiment ex = parseExperiment(walkExperiment("Walk").dump(), "walk.json");
        const auto& env = *ex.environment.simulator;
        QCOMPARE(env.observationSize(), 2);
        QCOMPARE(env.maxSteps(), 30);
        QVERIFY(env.actionSpace().discrete());
        QCOMPARE(env.actionSpace().size, 3);
        QCOMPARE(env.actionSpace().names, (std::vector<std::string>{"left", "stay", "right"}));
        const auto features = env.features();
        QCOMPARE(features.size(), size_t(3));
        QCOMPARE(features[0].name, std::string("x"));
        QCOMPARE(features[0].unit, std::string("m"));
        QCOMPARE(ex.environment.name(), std::string("walk_envs.Walk"));
        QCOMPARE(env.summary(), std::string("a walker on [-2, 2] steps left or right"));
        // The experiment writes back what it read.
        const json back = toJson(ex).at("environment");
        QCOMPARE(back.at("module"), json("walk_envs"));
        QCOMPARE(back.at("max_steps"), json(30));
    }

    // A state is replayed from its seed and actions, and continues as the original does.
    void statesAreReplayed()
    {
        const Experiment ex = parseExperiment(walkExperiment("Walk").dump(), "walk.json");
        auto a = ex.environment.simulator->makeSimulator();
        auto b = ex.environment.simulator->makeSimulator();
        std::mt19937_64 rng(7);
        a->reset(rng);
        for (float act : {2.0f, 2.0f, 0.0f, 2.0f})
            a->step(std::span<const float>(&act, 1), rng);
        b->loadState(a->saveState());
        QCOMPARE(b->time(), 4);
        for (float act : {2.0f, 0.0f}) {
            a->step(std::span<const float>(&act, 1), rng);
            b->step(std::span<const float>(&act, 1), rng);
            std::vector<float> oa(2), ob(2);
            a->observe(oa);
            b->observe(ob);
            QCOMPARE(ob, oa);
        }
        QVERIFY(QString::fromStdString(a->caption()).startsWith("x "));
        QVERIFY_THROWS_EXCEPTION(InputError, b->loadState(std::vector<double>{1.0, 3.0}));
    }

    void boxActionsAreScaledToTheirBounds()
    {
        const Experiment ex = parseExperiment(walkExperiment("Continuous").dump(), "walk.json");
        QVERIFY(!ex.environment.simulator->actionSpace().discrete());
        auto sim = ex.environment.simulator->makeSimulator();
        std::mt19937_64 rng(1);
        sim->reset(rng);
        std::vector<float> obs(2);
        for (const auto& [given, seen] : {std::pair{-1.0f, 0.0f}, {0.0f, 2.0f}, {1.0f, 4.0f}}) {
            sim->step(std::span<const float>(&given, 1), rng);
            sim->observe(obs);
            QCOMPARE(obs[1], seen); // the class saw [-1, 1] mapped onto its Box(0, 4)
        }
    }

    void featuresMayComeFromAFunction()
    {
        json e = walkExperiment("WithoutFeatures");
        QVERIFY(errorOf(e).contains("no method features(obs)"));
        e["environment"]["features"] = "walk_envs:nope";
        QVERIFY2(errorOf(e).contains("module 'walk_envs' has no function 'nope'"),
                 qPrintable(errorOf(e)));
        e["environment"]["features"] = "walk_envs";
        QVERIFY2(errorOf(e).contains("features: expected \"module:function\", got \"walk_envs\""),
                 qPrintable(errorOf(e)));
        e["environment"]["features"] = "walk_envs:walk_features";
        e["environment"]["class"] = "Walk";
        const Experiment ex = parseExperiment(e.dump(), "walk.json");
        QCOMPARE(ex.environment.simulator->features().size(), size_t(2));
    }

    // Each thread steps in its own host process: Python's GIL never serialises the workers.
    void eachThreadHasItsOwnHost()
    {
        const Experiment ex = parseExperiment(walkExperiment("Walk").dump(), "walk.json");
        const auto pidOf = [&](env::Simulator& sim) {
            std::mt19937_64 rng(1);
            sim.reset(rng);
            std::vector<double> f(3);
            sim.features(f);
            return f[2];
        };
        auto here1 = ex.environment.simulator->makeSimulator();
        auto here2 = ex.environment.simulator->makeSimulator();
        double there = 0.0;
        std::thread([&] {
            auto sim = ex.environment.simulator->makeSimulator();
            there = pidOf(*sim);
        }).join();
        QCOMPARE(pidOf(*here1), pidOf(*here2));
        QVERIFY(pidOf(*here1) != there);
    }

    void theSourceKeysTheStore()
    {
        const std::filesystem::path copy = m_dir.filePath("code").toStdString();
        std::filesystem::create_directories(copy);
        std::filesystem::copy_file(kPythonEnvs + "/walk_envs.py", copy / "walk_envs.py",
                                   std::filesystem::copy_options::overwrite_existing);
        json e = walkExperiment("Walk");
        const auto key = [&] {
            return store::evaluationContext(parseExperiment(e.dump(), "walk.json"), std::nullopt)
                .contextHash;
        };
        const auto original = key();
        e["environment"]["path"] = copy.string();
        QCOMPARE(key(), original); // where the module lies does not matter, only what it is
        {
            std::ofstream out(copy / "walk_envs.py", std::ios::app);
            out << "\n# changed\n";
        }
        QVERIFY(key() != original);
        e["environment"]["settings"] = {{"max_steps", 20}};
        const auto withSettings = key();
        QVERIFY(withSettings != original);
    }

    void badClassesAreNamed_data()
    {
        QTest::addColumn<QString>("module");
        QTest::addColumn<QString>("cls");
        QTest::addColumn<QString>("expected");
        QTest::newRow("no module") << "no_such_module"
                                   << "Walk"
                                   << "walk.json: environment.module: cannot import module "
                                      "'no_such_module': ModuleNotFoundError: No module named "
                                      "'no_such_module'";
        QTest::newRow("import raises") << "broken_import"
                                       << "Walk"
                                       << "cannot import module 'broken_import': RuntimeError: "
                                          "broken at import (traceback in ";
        QTest::newRow("no class") << "walk_envs"
                                  << "Nope"
                                  << "module 'walk_envs' has no class 'Nope'";
        QTest::newRow("no step") << "walk_envs"
                                 << "NoStep"
                                 << "walk_envs.NoStep: no method step";
        QTest::newRow("no features") << "walk_envs"
                                     << "NoFeatures"
                                     << "walk_envs.NoFeatures: no method features(obs)";
        QTest::newRow("reset arity")
            << "walk_envs"
            << "ResetOneValue"
            << "walk_envs.ResetOneValue.reset: returned list, Gymnasium's API has 2: (obs, info)";
        QTest::newRow("no time limit") << "walk_envs"
                                       << "NoTimeLimit"
                                       << "walk_envs.NoTimeLimit gives no time limit";
    }

    void badClassesAreNamed()
    {
        QFETCH(QString, module);
        QFETCH(QString, cls);
        QFETCH(QString, expected);
        json e = walkExperiment(cls.toStdString());
        e["environment"]["module"] = module.toStdString();
        if (cls == "NoTimeLimit")
            e["environment"].erase("max_steps");
        const QString error = errorOf(e);
        QVERIFY2(error.contains(expected), qPrintable(error));
        QVERIFY2(!error.contains('\n'), qPrintable(error));
    }

    void badConstructorSettingsAreNamed()
    {
        const QString error = errorOf(walkExperiment("Walk", {{"speed", 3}}));
        QVERIFY2(error.contains("walk_envs.Walk(**settings) raised TypeError: ") &&
                     error.contains("'speed'"),
                 qPrintable(error));
    }

    // Mid-episode failures: one line naming the method and the exception, never a crash.
    void stepFailuresAreNamed_data()
    {
        QTest::addColumn<QString>("cls");
        QTest::addColumn<QString>("expected");
        QTest::newRow("raises") << "Walk"
                                << "walk_envs.Walk.step raised ValueError: the step broke at 3";
        QTest::newRow("arity")
            << "FourValues"
            << "walk_envs.FourValues.step: returned 4 values, Gymnasium's API has 5";
        QTest::newRow("shape") << "WrongShape"
                               << "walk_envs.WrongShape.step: returned an observation of shape "
                                  "(3), 3 numbers instead of 2";
        QTest::newRow("nan") << "NanObservation"
                             << "walk_envs.NanObservation.step: returned an observation with NaN "
                                "at index 0";
        QTest::newRow("features") << "FeaturesRaise"
                                  << "walk_envs.FeaturesRaise.features raised KeyError: 'no such "
                                     "landmark'";
        QTest::newRow("host dies") << "HostCrash"
                                   << "walk_envs.HostCrash: the Python host exited with status 3";
    }

    void stepFailuresAreNamed()
    {
        QFETCH(QString, cls);
        QFETCH(QString, expected);
        const QString error = stepError(cls.toStdString(), 2);
        QVERIFY2(error.contains(expected), qPrintable(error));
        QVERIFY2(!error.contains('\n'), qPrintable(error));
    }

    // The class's own reward trains a target without a formula (train-target --reward).
    void theClassesOwnRewardTrainsATarget()
    {
        const QString file = m_dir.filePath("reward.json");
        QVERIFY(writeExperiment(file, walkExperiment("Walk")));
        const auto r = testing::runCli({"train-target", file, "--reward", "step-reward", "--out",
                                        m_dir.filePath("reward.ltp")});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.out.contains("trained the step-reward reward with ppo"), qPrintable(r.out));
        QVERIFY(QFile::exists(m_dir.filePath("reward.ltp")));
    }

    // Every command that evaluates candidates runs on a Python class.
    void exhaustiveAndLandscapeRun()
    {
        json e = walkExperiment("Walk");
        e["predicates"].erase(1); // two predicates: a handful of classes
        e["target"] = {{"spec", "F(psi_right) & G(!psi_left)"}};
        const QString file = m_dir.filePath("two.json");
        QVERIFY(writeExperiment(file, e));
        for (const char* command : {"exhaustive", "landscape"}) {
            const QString dir = m_dir.filePath(QString("two-") + command);
            const auto r = testing::runCli(
                {command, file, "--threads", "2", "--no-store", "--out", dir, "--quiet"});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QVERIFY(QFile::exists(dir + "/results.json"));
        }
    }

    // SAC trains through the product task on a Python class with box actions.
    void sacTrainsOnABoxClass()
    {
        const QString file = m_dir.filePath("sac.json");
        QVERIFY(writeExperiment(file, walkExperiment("Continuous")));
        const auto r =
            testing::runCli({"train-target", file, "--spec", "F(psi_right) & G(!psi_far)", "--set",
                             "learner.type=sac", "--set", "learner.sac.steps=400", "--out",
                             m_dir.filePath("sac.ltp"), "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.out.contains("with sac (seed 1): 400 environment steps"), qPrintable(r.out));
    }

    // A search whose environment raises mid-run: exit 2, one line with the candidate, the
    // traceback in the log, and every evaluation finished before it kept.
    void aFailingSearchKeepsWhatFinished()
    {
        json e = walkExperiment("Walk", {{"fail_after", 9000}});
        e["search"] = {{"starts", 4}, {"max_steps", 6}, {"seed", 1}};
        const QString file = m_dir.filePath("failing.json");
        QVERIFY(writeExperiment(file, e));
        const QString store = m_dir.filePath("failing.db");
        const auto r = testing::runCli({"search", file, "--threads", "1", "--store", store, "--out",
                                        m_dir.filePath("failing-out"), "--quiet"});
        QCOMPARE(r.code, 2);
        const QString line = r.err.trimmed();
        QVERIFY2(!line.contains('\n'), qPrintable(r.err));
        QVERIFY2(line.contains("walk_envs.py: environment walk_envs.Walk failed on candidate ") &&
                     line.contains(": walk_envs.Walk.step raised ValueError: the step broke at "),
                 qPrintable(line));
        QVERIFY2(line.contains("(traceback in " + m_dir.filePath("log/python.log")),
                 qPrintable(line));
        QFile log(m_dir.filePath("log/python.log"));
        QVERIFY(log.open(QIODevice::ReadOnly));
        const QString traceback = QString::fromUtf8(log.readAll());
        QVERIFY2(traceback.contains("Traceback (most recent call last)") &&
                     traceback.contains("in broken") && traceback.contains("ValueError"),
                 qPrintable(traceback));
        const int evaluations = testing::storedEvaluations(store);
        QVERIFY2(evaluations > 0, qPrintable(QString::number(evaluations)));
    }

private:
    QTemporaryDir m_dir;
};

QTEST_GUILESS_MAIN(TestPythonEnv)
#include "tst_python_env.moc"
