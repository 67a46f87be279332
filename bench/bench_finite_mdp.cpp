// Finite-MDP files at scale: a random sparse MDP (default 10^5 states, 4 actions, 3 successors
// per row: 1.2 million transitions) written in the file format, read back (the median of 5
// reads), and one candidate solved and scored exactly on it (the median of 5 candidates, one
// thread). A benchmark, not a test.
//   bench_finite_mdp [STATES] [ACTIONS] [SUCCESSORS]
#include "env/finite_mdp/finite_mdp_file.h"
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "search/exact_hooks.h"
#include "search/run_setup.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

using namespace ltlens;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point since)
{
    return std::chrono::duration<double>(Clock::now() - since).count();
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// A seeded random MDP: successors uniform over all states, random probabilities, 1% of the
// states terminal, two features (a "distance" in [0, 10) and a coin).
env::finite_mdp::FiniteMdpData randomMdp(int states, int actions, int successors)
{
    std::mt19937_64 rng(12345);
    std::uniform_int_distribution<int> state(0, states - 1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    auto m = std::make_shared<env::FiniteModel>();
    m->stateCount = states;
    m->actionCount = actions;
    m->horizon = 200;
    m->initial = {{0, 1.0}};
    m->featureCount = 2;
    m->rowStart.push_back(0);
    for (int s = 0; s < states; ++s) {
        const bool terminal = s != 0 && unit(rng) < 0.01;
        m->terminal.push_back(terminal ? 1 : 0);
        m->featureValues.push_back(10.0 * unit(rng));
        m->featureValues.push_back(unit(rng) < 0.1 ? 0.0 : 1.0);
        for (int a = 0; a < actions; ++a) {
            if (!terminal) {
                std::vector<double> w(static_cast<size_t>(successors));
                double total = 0.0;
                for (auto& x : w)
                    total += (x = unit(rng) + 1e-3);
                for (double x : w) {
                    m->next.push_back(state(rng));
                    m->probability.push_back(x / total);
                }
            }
            m->rowStart.push_back(static_cast<std::int64_t>(m->next.size()));
        }
    }
    env::finite_mdp::FiniteMdpData data;
    data.model = m;
    data.features = {{"d_goal", "", ""}, {"safe", "", ""}};
    return data;
}

} // namespace

int main(int argc, char** argv)
{
    const int states = argc > 1 ? std::max(1, std::atoi(argv[1])) : 100000;
    const int actions = argc > 2 ? std::max(1, std::atoi(argv[2])) : 4;
    const int successors = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
    const auto dir = std::filesystem::temp_directory_path() / "ltlens_bench_finite_mdp";
    std::filesystem::create_directories(dir);
    const auto file = dir / "random.ltmdp";
    env::finite_mdp::writeFiniteMdpFile(file, randomMdp(states, actions, successors));
    std::vector<double> reads;
    std::size_t transitions = 0;
    for (int k = 0; k < 5; ++k) {
        const auto t0 = Clock::now();
        transitions = env::finite_mdp::readFiniteMdpFile(file).model->next.size();
        reads.push_back(seconds(t0));
    }
    std::printf("model: %d states, %d actions, %zu transitions, %.1f MB on disk\n", states,
                actions, transitions, static_cast<double>(std::filesystem::file_size(file)) / 1e6);
    std::printf("read (checked): median %.3f s over 5 reads\n", median(reads));

    const nlohmann::json experiment = {
        {"name", "random"},
        {"environment", {{"type", "finite-mdp"}, {"file", file.string()}}},
        {"predicates",
         {{{"name", "psi_goal"}, {"feature", "d_goal"}, {"threshold", 0.5}},
          {{"name", "psi_bad"}, {"feature", "safe"}, {"threshold", 0.5}},
          {{"name", "psi_near"}, {"feature", "d_goal"}, {"threshold", 3.0}}}},
        {"target", {{"spec", "F(psi_goal) & G(!psi_bad)"}}},
        {"search", {{"unused_predicates", true}}}};
    const auto t0 = Clock::now();
    const Experiment ex = parseExperiment(experiment.dump(), (dir / "random.json").string());
    const auto setup = ex.environment.exactHooks()->prepare(ex, std::nullopt, {});
    std::printf("set-up (read, product, target solved): %.3f s\n", seconds(t0));
    std::vector<double> times;
    for (const char* spec : {"F(psi_near) & G(!psi_bad)", "F(psi_goal) & G(psi_near | !psi_bad)",
                             "F(psi_goal & !psi_near) & G(!psi_bad)", "F(!psi_bad) & G(psi_near)",
                             "F(psi_goal | psi_near) & G(!psi_bad)"}) {
        const auto e = logic::parseExplanation(spec, ex.predicates);
        const auto t1 = Clock::now();
        const auto r = setup.evaluator->evaluate(e);
        times.push_back(seconds(t1));
        std::printf("  %-42s wkl %.3e  %d sweeps  %.3f s\n", spec, r.wkl, r.sweeps, times.back());
    }
    std::printf("one candidate: median %.3f s, max %.3f s (1 thread)\n", median(times),
                *std::max_element(times.begin(), times.end()));
    std::filesystem::remove_all(dir);
    return 0;
}
