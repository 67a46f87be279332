// Finite-MDP files: the format read back exactly, every malformed file refused with one line
// naming the file and the field or index, the environment they make, table policies, and the
// whole exact path from the command line.
#include "env/finite_mdp/finite_mdp_environment.h"
#include "env/finite_mdp/finite_mdp_file.h"
#include "experiment/experiment.h"
#include "policy/policy_file.h"
#include "policy/state_table.h"
#include "store/run_compare.h"
#include "support/json_file.h"
#include "support/run_cli.h"
#include "util/errors.h"
#include "util/memory_limit.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;
using env::finite_mdp::FiniteMdpData;
using json = nlohmann::json;

namespace {

const std::vector<std::string> kLake = {"SFFF", "FHFH", "FFFH", "HFFG"};

// FrozenLake 4x4 as Gymnasium defines it: actions left, down, right, up; on ice the agent moves
// in the intended direction or one of the two perpendicular ones, each with probability 1/3;
// holes and the goal end the episode.
FiniteMdpData frozenLake(bool slippery = true)
{
    const int n = 4;
    auto m = std::make_shared<env::FiniteModel>();
    m->stateCount = n * n;
    m->actionCount = 4;
    m->actionNames = {"left", "down", "right", "up"};
    m->horizon = 100;
    m->initial = {{0, 1.0}};
    m->featureCount = 2;
    const auto cell = [&](int s) {
        return kLake[static_cast<size_t>(s / n)][static_cast<size_t>(s % n)];
    };
    const auto move = [&](int s, int a) {
        int r = s / n, c = s % n;
        if (a == 0)
            c = std::max(c - 1, 0);
        else if (a == 1)
            r = std::min(r + 1, n - 1);
        else if (a == 2)
            c = std::min(c + 1, n - 1);
        else
            r = std::max(r - 1, 0);
        return r * n + c;
    };
    m->rowStart.push_back(0);
    for (int s = 0; s < m->stateCount; ++s) {
        const bool end = cell(s) == 'H' || cell(s) == 'G';
        m->terminal.push_back(end ? 1 : 0);
        double dGoal = std::abs(s / n - 3) + std::abs(s % n - 3), dHole = 1e9;
        for (int h = 0; h < m->stateCount; ++h)
            if (cell(h) == 'H')
                dHole = std::min<double>(dHole, std::abs(s / n - h / n) + std::abs(s % n - h % n));
        m->featureValues.push_back(dGoal);
        m->featureValues.push_back(dHole);
        for (int a = 0; a < 4; ++a) {
            if (!end) {
                std::vector<std::pair<int, double>> row;
                for (int d : slippery ? std::vector<int>{(a + 3) % 4, a, (a + 1) % 4}
                                      : std::vector<int>{a}) {
                    const int next = move(s, d);
                    const double p = 1.0 / (slippery ? 3.0 : 1.0);
                    auto it = std::find_if(row.begin(), row.end(),
                                           [&](const auto& e) { return e.first == next; });
                    if (it == row.end())
                        row.emplace_back(next, p);
                    else
                        it->second += p;
                }
                for (const auto& [next, p] : row) {
                    m->next.push_back(next);
                    m->probability.push_back(p);
                }
            }
            m->rowStart.push_back(static_cast<std::int64_t>(m->next.size()));
        }
    }
    FiniteMdpData data;
    data.model = m;
    data.features = {{"d_goal", "cells", "steps to the goal"},
                     {"d_hole", "cells", "steps to the nearest hole"}};
    data.gridRows = kLake;
    data.gridRoles = {{'H', "hazard"}, {'G', "goal"}};
    for (int s = 0; s < m->stateCount; ++s) {
        data.position.push_back(s % n);
        data.position.push_back(s / n);
    }
    data.title = "FrozenLake 4x4";
    return data;
}

FiniteMdpData copyOf(const FiniteMdpData& d)
{
    FiniteMdpData c = d;
    c.model = std::make_shared<env::FiniteModel>(*d.model);
    return c;
}

json lakeExperiment(const std::string& file, const json& target)
{
    return {{"name", "lake"},
            {"environment", {{"type", "finite-mdp"}, {"file", file}}},
            {"predicates",
             {{{"name", "psi_goal"}, {"feature", "d_goal"}, {"threshold", 0.5}},
              {{"name", "psi_hole"}, {"feature", "d_hole"}, {"threshold", 0.5}},
              {{"name", "psi_near"}, {"feature", "d_hole"}, {"threshold", 1.5}}}},
            {"target", target},
            // The targets are trained at another temperature than the candidates.
            {"learner", {{"type", "soft-vi"}, {"calibrate_temperature", true}}},
            {"search", {{"unused_predicates", true}}}};
}

std::string fileBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

void writeBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// A fork: from the start, action 0 reaches the goal and action 1 a hole; both end the episode.
FiniteMdpData forkModel()
{
    auto m = std::make_shared<env::FiniteModel>();
    m->stateCount = 3;
    m->actionCount = 2;
    m->horizon = 5;
    m->initial = {{0, 1.0}};
    m->rowStart = {0, 1, 2, 2, 2, 2, 2};
    m->next = {1, 2};
    m->probability = {1.0, 1.0};
    m->terminal = {0, 1, 1};
    m->featureCount = 2;
    m->featureValues = {1.0, 1.0, 0.0, 1.0, 1.0, 0.0}; // d_goal, d_hole
    FiniteMdpData data;
    data.model = m;
    data.features = {{"d_goal", "", ""}, {"d_hole", "", ""}};
    return data;
}

} // namespace

class TestFiniteMdp : public QObject {
    Q_OBJECT

    QTemporaryDir m_dir;

    std::string path(const char* name) const { return m_dir.filePath(name).toStdString(); }

    // The message of reading `data` once written; empty when it is accepted.
    std::string refusal(const FiniteMdpData& data)
    {
        const std::string file = path("bad.ltmdp");
        env::finite_mdp::writeFiniteMdpFile(file, data);
        return refusalOfFile(file);
    }
    static std::string refusalOfFile(const std::string& file)
    {
        try {
            env::finite_mdp::readFiniteMdpFile(file);
        } catch (const InputError& err) {
            return err.what();
        }
        return {};
    }

    void expectRefused(const FiniteMdpData& data, const std::string& expected)
    {
        const std::string message = refusal(data);
        QVERIFY2(message.rfind(path("bad.ltmdp") + ": ", 0) == 0, message.c_str());
        QVERIFY2(message.find(expected) != std::string::npos, message.c_str());
        QVERIFY2(message.find('\n') == std::string::npos, message.c_str());
    }

    // A header field of a written file replaced (the size line updated with it).
    std::string withHeader(const std::function<void(json&)>& edit)
    {
        const std::string good = path("good.ltmdp");
        env::finite_mdp::writeFiniteMdpFile(good, frozenLake());
        const std::string bytes = fileBytes(good);
        const size_t line1 = bytes.find('\n'), line2 = bytes.find('\n', line1 + 1);
        const size_t size = std::stoul(bytes.substr(line1 + 1, line2 - line1 - 1));
        json header = json::parse(bytes.substr(line2 + 1, size));
        edit(header);
        const std::string text = header.dump();
        const std::string file = path("edited.ltmdp");
        writeBytes(file, bytes.substr(0, line1 + 1) + std::to_string(text.size()) + "\n" + text +
                             bytes.substr(line2 + 1 + size));
        return refusalOfFile(file);
    }

private slots:
    void initTestCase() { QVERIFY(m_dir.isValid()); }

    void aWrittenModelReadsBackExactly()
    {
        const FiniteMdpData lake = frozenLake();
        const std::string file = path("lake.ltmdp");
        env::finite_mdp::writeFiniteMdpFile(file, lake);
        const FiniteMdpData back = env::finite_mdp::readFiniteMdpFile(file);
        const auto &a = *lake.model, &b = *back.model;
        QCOMPARE(b.stateCount, 16);
        QCOMPARE(b.actionCount, 4);
        QCOMPARE(b.rowStart, a.rowStart);
        QCOMPARE(b.next, a.next);
        QCOMPARE(b.probability, a.probability);
        QCOMPARE(b.initial, a.initial);
        QCOMPARE(b.terminal, a.terminal);
        QCOMPARE(b.featureValues, a.featureValues);
        QCOMPARE(b.horizon, 100);
        QCOMPARE(b.actionNames, a.actionNames);
        QCOMPARE(back.position, lake.position);
        QCOMPARE(back.gridRows, kLake);
        QCOMPARE(back.gridRoles.at('H'), std::string("hazard"));
        QCOMPARE(back.features.at(1).name, std::string("d_hole"));
        QCOMPARE(back.title, std::string("FrozenLake 4x4"));
    }

    void everyMalformedModelIsNamed()
    {
        QCOMPARE(refusal(frozenLake()), std::string());
        {
            auto d = copyOf(frozenLake());
            d.model->probability[0] = 0.5;
            expectRefused(d, "finite model: state 0, action 0: the probabilities sum to");
        }
        {
            auto d = copyOf(frozenLake());
            d.model->probability[1] = -0.25;
            expectRefused(d, "state 0, action 0: probability -0.250000 is negative or NaN");
        }
        {
            auto d = copyOf(frozenLake());
            d.model->probability[2] = std::numeric_limits<double>::quiet_NaN();
            expectRefused(d, "is negative or NaN");
        }
        {
            auto d = copyOf(frozenLake());
            d.model->next[3] = 16;
            expectRefused(d, "successor 16 is outside [-1, 16)");
        }
        {
            auto d = copyOf(frozenLake());
            d.model->featureValues[5] = std::numeric_limits<double>::quiet_NaN();
            expectRefused(d, "feature 1 of state 2 is NaN");
        }
        {
            auto d = copyOf(frozenLake());
            d.model->terminal[1] = 1;
            expectRefused(d, "state 1, action 0: a terminal state has outgoing mass");
        }
        {
            auto d = copyOf(frozenLake());
            d.model->initial = {{20, 1.0}};
            expectRefused(d, "initial: state 20");
        }
        {
            auto d = copyOf(frozenLake());
            d.model->probability.pop_back(); // one fewer than the successors
            expectRefused(d, "arrays.probability.count:");
        }
        {
            auto d = copyOf(frozenLake());
            d.features.push_back({"d_goal", "", ""});
            expectRefused(d, "features[2].name: 'd_goal' is named twice");
        }
    }

    void headersThatDisagreeAreNamed()
    {
        QVERIFY(withHeader([](json&) {}).empty());
        std::string m = withHeader([](json& h) { h["states"] = 17; });
        QVERIFY2(
            m.find("arrays.row_start.count: 65 disagrees with the header's sizes, which give 69") !=
                std::string::npos,
            m.c_str());
        m = withHeader([](json& h) { h["arrays"]["next"]["dtype"] = "int64"; });
        QVERIFY2(m.find("arrays.next.dtype: expected \"int32\"") != std::string::npos, m.c_str());
        m = withHeader([](json& h) { h["arrays"]["features"]["offset"] = 1 << 20; });
        QVERIFY2(m.find("arrays.features: bytes 1048576 to") != std::string::npos, m.c_str());
        m = withHeader([](json& h) { h.erase("horizon"); });
        QVERIFY2(m.find("horizon: missing") != std::string::npos, m.c_str());
        m = withHeader([](json& h) { h["features"][0]["name"] = "2d"; });
        QVERIFY2(m.find("features[0].name: '2d' is not a name") != std::string::npos, m.c_str());
    }

    void filesThatAreNotModelsAreNamed()
    {
        const std::string file = path("lake.ltmdp");
        env::finite_mdp::writeFiniteMdpFile(file, frozenLake());
        const std::string bytes = fileBytes(file);
        const std::string other = path("other.ltmdp");
        writeBytes(other, "{\"states\": 3}");
        QVERIFY(refusalOfFile(other).find("not a finite-MDP file") != std::string::npos);
        writeBytes(other, "ltlens-finite-mdp 2\n" + bytes.substr(bytes.find('\n') + 1));
        QVERIFY(refusalOfFile(other).find("format version '2' is not known") != std::string::npos);
        writeBytes(other, bytes.substr(0, bytes.size() - 20));
        const std::string truncated = refusalOfFile(other);
        QVERIFY2(truncated.find("lie beyond the file's") != std::string::npos, truncated.c_str());
        writeBytes(other, "ltlens-finite-mdp 1\n12\n{\"states\": 3");
        QVERIFY(refusalOfFile(other).find("header: not a JSON object") != std::string::npos);
        QVERIFY(refusalOfFile(path("missing.ltmdp")).find("cannot be read") != std::string::npos);
    }

    void aModelTooLargeForTheLimitSaysHowLarge()
    {
        const std::string file = path("lake.ltmdp");
        env::finite_mdp::writeFiniteMdpFile(file, frozenLake());
        setMemoryLimit(1000);
        const std::string m = refusalOfFile(file);
        setMemoryLimit(kDefaultMemoryLimit);
        QVERIFY2(m.find("the finite model (16 states, ") != std::string::npos &&
                     m.find("the memory limit is ") != std::string::npos,
                 m.c_str());
    }

    void theEnvironmentShowsAndSimulatesTheModel()
    {
        const std::string file = path("lake.ltmdp");
        env::finite_mdp::writeFiniteMdpFile(file, frozenLake());
        const auto environment = env::finite_mdp::finiteMdpType().create({{"file", file}});
        QCOMPARE(environment->observationSize(), 1);
        QCOMPARE(environment->actionSpace().size, 4);
        QCOMPARE(environment->actionSpace().names.at(3), std::string("up"));
        QCOMPARE(environment->maxSteps(), 100);
        QVERIFY(environment->summary().find("16 states, 4 actions") != std::string::npos);
        const auto model = environment->finiteModel();
        QVERIFY(model && model->scene && model->caption);
        const env::Scene scene = model->scene(5);
        QCOMPARE(scene.shapes.size(), size_t(17)); // 16 cells and the agent
        QCOMPARE(scene.shapes[5].role, std::string("hazard"));
        QCOMPARE(scene.shapes.back().x, 1.5);
        QCOMPARE(scene.shapes.back().y, 1.5);
        QCOMPARE(model->caption(5), std::string("state 5, row 1, column 1, terminal"));
        QCOMPARE(model->caption(6), std::string("state 6, row 1, column 2"));
        // The simulator follows the rows: from the start, "down" on ice never reaches state 2.
        auto sim = environment->makeSimulator();
        std::mt19937_64 rng(7);
        int seen[16] = {};
        for (int episode = 0; episode < 300; ++episode) {
            sim->reset(rng);
            const float down = 1.0F;
            sim->step(std::span<const float>(&down, 1), rng);
            float obs = 0;
            sim->observe(std::span<float>(&obs, 1));
            ++seen[static_cast<int>(obs)];
        }
        QCOMPARE(seen[2], 0);
        QVERIFY(seen[0] > 60 && seen[1] > 60 && seen[4] > 60);
        QCOMPARE(seen[0] + seen[1] + seen[4], 300);
        bool threw = false;
        try {
            env::finite_mdp::finiteMdpType().create(json::object());
        } catch (const env::SettingsError& err) {
            threw = std::string(err.what()).rfind("file: required", 0) == 0;
        }
        QVERIFY(threw);
    }

    void aTablePolicyOfAnotherShapeIsRefused()
    {
        Eigen::MatrixXd table = Eigen::MatrixXd::Constant(3, 4, std::log(0.25));
        const std::string file = path("small.ltp");
        policy::saveStateTablePolicy(file, "finite-mdp", table, "",
                                     policy::TorchScriptPolicy::Format::WeightsOnly);
        const auto p = policy::TorchScriptPolicy::load(file);
        QCOMPARE(policy::stateTableStates(p).value_or(0), 3);
        const auto back = policy::stateTableLogPolicy(p, "finite-mdp", 3, 4);
        QVERIFY((back.array() - std::log(0.25)).abs().maxCoeff() < 1e-6);
        std::string message;
        try {
            policy::stateTableLogPolicy(p, "finite-mdp", 16, 4);
        } catch (const InputError& err) {
            message = err.what();
        }
        QCOMPARE(message,
                 file + ": the table policy has 3 states x 4 actions; the model has 16 x 4");
    }

    void theCommandLineExplainsAFiniteMdp()
    {
        const std::string model = path("lake.ltmdp");
        env::finite_mdp::writeFiniteMdpFile(model, frozenLake());
        const QString experiment = m_dir.filePath("lake.json");
        std::ofstream(experiment.toStdString())
            << lakeExperiment("lake.ltmdp", {{"spec", "F(psi_goal) & G(!psi_hole)"}}).dump(2);
        const QString policy = m_dir.filePath("lake.ltp");
        const auto train =
            testing::runCli({"train-target", experiment, "--spec", "F(psi_goal) & G(!psi_hole)",
                             "--set", "learner.temperature=0.01", "--set",
                             "learner.calibrate_temperature=false", "--out", policy});
        QVERIFY2(train.code == 0, qPrintable(train.err));
        QVERIFY2(train.out.contains("P(goal) "), qPrintable(train.out));
        const auto p = policy::TorchScriptPolicy::load(policy.toStdString());
        QCOMPARE(p.info().env, std::string("finite-mdp"));
        QCOMPARE(policy::stateTableStates(p).value_or(0), 16);
        const auto search = testing::runCli({"exhaustive", experiment, "--policy", policy, "--out",
                                             m_dir.filePath("out"), "--quiet", "--no-store"});
        QVERIFY2(search.code == 0, qPrintable(search.err));
        QVERIFY2(search.out.contains("(found)"), qPrintable(search.out));
        const json results = testing::readJson(m_dir.filePath("out/results.json"));
        QVERIFY(results.at("twins").is_array() && !results.at("twins").empty());
        // search.strategy = auto (the default): 120 classes in milliseconds fit any budget.
        const auto automatic = testing::runCli({"search", experiment, "--policy", policy, "--out",
                                                m_dir.filePath("auto"), "--quiet", "--no-store"});
        QVERIFY2(automatic.code == 0, qPrintable(automatic.err));
        QVERIFY2(automatic.out.contains("every class evaluated: no better formula was missed"),
                 qPrintable(automatic.out));
        const json a = testing::readJson(m_dir.filePath("auto/results.json"));
        QCOMPARE(a.at("strategy").get<std::string>(), std::string("auto: every class"));
        QVERIFY(a.at("every_class_evaluated").get<bool>());
        // With no budget to speak of it keeps starting until three starts agree on the best.
        const auto starts =
            testing::runCli({"search", experiment, "--policy", policy, "--set",
                             "search.budget_seconds=1e-9", "--set", "search.starts=2", "--out",
                             m_dir.filePath("starts"), "--quiet", "--no-store"});
        QVERIFY2(starts.code == 0, qPrintable(starts.err));
        const json b = testing::readJson(m_dir.filePath("starts/results.json"));
        QCOMPARE(b.at("strategy").get<std::string>(), std::string("auto: 2 starts"));
        QVERIFY2(starts.out.contains("stopped by the 1e-09 s budget"), qPrintable(starts.out));
        QCOMPARE(b.at("searches").size(), size_t(2));
        const json stats = b.at("start_statistics");
        QVERIFY(stats.at("miss_estimate").get<double>() >= 0.0 &&
                stats.at("miss_estimate").get<double>() <= 1.0);
    }

    void fidelityIsExactAndScreenRanksByIt()
    {
        env::finite_mdp::writeFiniteMdpFile(path("fork.ltmdp"), forkModel());
        const QString experiment = m_dir.filePath("fork.json");
        json fork = lakeExperiment("fork.ltmdp", {{"spec", "F(psi_goal) & G(!psi_hole)"}});
        fork["predicates"].erase(2);
        std::ofstream(experiment.toStdString()) << fork.dump(2);
        const auto r = testing::runCli(
            {"evaluate", experiment, "--spec", "F(psi_goal) & G(!psi_hole)", "--json"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json e = json::parse(r.out.toStdString());
        // A random policy takes the goal's branch half of the time; the target nearly always.
        QVERIFY(std::abs(e.at("uniform_satisfaction").get<double>() - 0.5) < 1e-12);
        QVERIFY(e.at("target_satisfaction").get<double>() > 0.99);
        QVERIFY(std::abs(e.at("target_satisfaction").get<double>() -
                         e.at("goal_probability").get<double>()) < 1e-9);
        const QString csv = m_dir.filePath("screen.csv");
        const auto screen = testing::runCli({"screen", experiment, "--csv", csv});
        QVERIFY2(screen.code == 0, qPrintable(screen.err));
        const QStringList lines = screen.out.split('\n');
        // Ranked first with the one other formula the fork cannot tell apart from it.
        QVERIFY2(lines.size() > 3 && lines[1].contains("100.0%") && lines[1].contains("50.0%") &&
                     lines[2].contains("100.0%") && lines[2].contains("50.0%") &&
                     (lines[1] + lines[2]).contains("F(psi_goal) & G(!psi_hole)") &&
                     !lines[3].contains("100.0%"),
                 qPrintable(screen.out));
        QVERIFY(QFile::exists(csv));
        // Simulators are screened on recorded episodes, which evaluation.fidelity turns off.
        const char* const parkingExperiment =
            LTLENS_SOURCE_DIR "/resources/experiments/parking_paper.json";
        const auto off =
            testing::runCli({"screen", parkingExperiment, "--set", "evaluation.fidelity=false"});
        QCOMPARE(off.code, 2);
        QVERIFY2(off.err.contains("parking_paper.json: evaluation.fidelity: screen on parking "
                                  "needs the fidelity episodes (set it to true)"),
                 qPrintable(off.err));
        const auto parking = testing::runCli(
            {"screen", parkingExperiment, "--policy",
             LTLENS_SOURCE_DIR "/resources/policies/parking_target.pt", "--set",
             "evaluation.episodes=32", "--set", "evaluation.samples=200", "--top", "3"});
        QVERIFY2(parking.code == 0, qPrintable(parking.err));
        QVERIFY2(parking.out.contains("classes screened") &&
                     parking.out.contains("(Monte Carlo, 32 episodes each;"),
                 qPrintable(parking.out));
    }

    void runsOfOneExperimentAreCompared()
    {
        QCOMPARE(store::kendallTau({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0);
        QCOMPARE(store::kendallTau({1, 2, 3}, {3, 2, 1}), -1.0);
        QVERIFY(std::abs(store::kendallTau({1, 2, 3, 4}, {1, 3, 2, 4}) - 2.0 / 3.0) < 1e-12);
        QVERIFY(std::isnan(store::kendallTau({1}, {1})));
        env::finite_mdp::writeFiniteMdpFile(path("lake.ltmdp"), frozenLake());
        const QString experiment = m_dir.filePath("cmp.json");
        std::ofstream(experiment.toStdString())
            << lakeExperiment("lake.ltmdp", {{"spec", "F(psi_goal) & G(!psi_hole)"}}).dump(2);
        const QString db = m_dir.filePath("cmp.db");
        for (const char* seed : {"1", "2"})
            QCOMPARE(testing::runCli({"search", experiment, "--set", "search.strategy=paper",
                                      "--seed", seed, "--store", db, "--out",
                                      m_dir.filePath(QString("cmp") + seed), "--quiet"})
                         .code,
                     0);
        json other = lakeExperiment("lake.ltmdp", {{"spec", "F(psi_goal) & G(!psi_hole)"}});
        other["predicates"][2]["threshold"] = 2.5;
        const QString otherFile = m_dir.filePath("other.json");
        std::ofstream(otherFile.toStdString()) << other.dump(2);
        QCOMPARE(testing::runCli({"exhaustive", otherFile, "--store", db, "--out",
                                  m_dir.filePath("cmp3"), "--quiet"})
                     .code,
                 0);
        const auto r = testing::runCli({"runs", db, "compare", "1", "2"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        QVERIFY2(r.out.contains("| Run | Explanation | wKL div. | Searched specs [%] | Plausible "
                                "| Settings |") &&
                     r.out.contains("| (the first run) |") &&
                     r.out.contains("| search.seed = 2 |") && r.out.contains("| 1 - 2 |") &&
                     r.out.contains("| both |"),
                 qPrintable(r.out));
        const auto refused = testing::runCli({"runs", db, "compare", "1", "3"});
        QCOMPARE(refused.code, 2);
        QVERIFY2(refused.err.contains("runs 1 and 3 are not of one experiment: the predicates "
                                      "differ (give --force to compare them anyway)"),
                 qPrintable(refused.err));
        QCOMPARE(testing::runCli({"runs", db, "compare", "1", "3", "--force"}).code, 0);
        QCOMPARE(testing::runCli({"runs", db, "compare", "1"}).code, 2);
        // The score column is named for the score the runs rank by.
        QCOMPARE(
            testing::runCli({"exhaustive", experiment, "--set", "evaluation.score=optimality-gap",
                             "--store", db, "--out", m_dir.filePath("cmp4"), "--quiet"})
                .code,
            0);
        const auto gap = testing::runCli({"runs", db, "compare", "4", "4"});
        QVERIFY2(gap.code == 0 && gap.out.contains("| Run | Explanation | Opt. gap | Searched"),
                 qPrintable(gap.out + gap.err));
        const auto mixed = testing::runCli({"runs", db, "compare", "1", "4", "--force"});
        QVERIFY2(mixed.code == 0 && mixed.out.contains("| Explanation | wKL div. or opt. gap |"),
                 qPrintable(mixed.out + mixed.err));
    }

    void aBadModelFileStopsTheCommandWithOneLine()
    {
        auto d = copyOf(frozenLake());
        d.model->probability[0] = 0.5;
        env::finite_mdp::writeFiniteMdpFile(path("broken.ltmdp"), d);
        const QString experiment = m_dir.filePath("broken.json");
        std::ofstream(experiment.toStdString())
            << lakeExperiment("broken.ltmdp", {{"spec", "F(psi_goal) & G(!psi_hole)"}}).dump(2);
        const auto r = testing::runCli(
            {"exhaustive", experiment, "--out", m_dir.filePath("o2"), "--quiet", "--no-store"});
        QCOMPARE(r.code, 2);
        QCOMPARE(r.err.trimmed().count('\n'), 0);
        QVERIFY2(r.err.contains(QString::fromStdString(path("broken.ltmdp")) +
                                ": finite model: state 0, action 0: the probabilities sum to"),
                 qPrintable(r.err));
        QVERIFY(!QFile::exists(m_dir.filePath("o2/results.json")));
        // The file is a field of "environment" itself, not of a settings object.
        json inSettings = lakeExperiment("broken.ltmdp", {{"spec", "F(psi_goal) & G(!psi_hole)"}});
        inSettings["environment"] = {{"type", "finite-mdp"},
                                     {"settings", {{"file", "broken.ltmdp"}}}};
        std::ofstream(experiment.toStdString()) << inSettings.dump(2);
        const auto s = testing::runCli(
            {"exhaustive", experiment, "--out", m_dir.filePath("o3"), "--quiet", "--no-store"});
        QCOMPARE(s.code, 2);
        QVERIFY2(s.err.contains("environment.settings: finite-mdp takes its settings as fields of "
                                "\"environment\" itself (file)"),
                 qPrintable(s.err));
    }
};

QTEST_GUILESS_MAIN(TestFiniteMdp)
#include "tst_finite_mdp.moc"
