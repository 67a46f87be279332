// Environment steps per second of the point-mass example, the same source built into this
// program and loaded as a plugin, measured side by side in one run (rounds alternate, medians
// reported). A benchmark: nothing here passes or fails.
//
//   bench_plugin [--steps N] [--rounds R]
#include "env/registry.h"
#include "learn/rl/product_task.h"
#include "logic/parser.h"
#include "search/step_benchmark.h"

#include <ltlens/plugin.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

// The example's entry point, compiled into this program from the same source as the plugin.
extern "C" LtlensPluginInfo ltlens_environment_plugin(void);

namespace {

using namespace ltlens;

struct Rates {
    std::vector<double> simulator, product;
};

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

void timeOnce(const env::EnvironmentType& type, long long steps, std::uint64_t seed, Rates& out)
{
    const auto environment = type.create(nlohmann::json::object());
    const logic::PredicateSet predicates(
        {{"psi_goal", "d_goal", 0.2, ""}, {"psi_obs", "d_obstacle", 0.0, ""}});
    automaton::RewardConfig reward;
    reward.kind = automaton::RewardConfig::Kind::Dense;
    const learn::ProductTask task(environment, type.name,
                                  logic::parseExplanation("F(psi_goal) & G(!psi_obs)", predicates),
                                  predicates, reward);
    std::mt19937_64 rng(seed);
    out.simulator.push_back(search::timeSimulator(*environment, steps, rng).stepsPerSecond());
    out.product.push_back(search::timeProduct(task, steps, rng).stepsPerSecond());
}

} // namespace

int main(int argc, char** argv)
{
    long long steps = 2000000;
    int rounds = 7;
    for (int k = 1; k + 1 < argc; k += 2) {
        if (std::strcmp(argv[k], "--steps") == 0)
            steps = std::stoll(argv[k + 1]);
        else if (std::strcmp(argv[k], "--rounds") == 0)
            rounds = std::stoi(argv[k + 1]);
    }
    const auto* builtIn = static_cast<const env::EnvironmentType*>(ltlens_environment_plugin().descriptor);
    const env::LoadedPlugin& plugin = env::loadPlugin(LTLENS_BENCH_PLUGIN);
    Rates a, b;
    for (int r = 0; r < rounds; ++r) {
        timeOnce(*builtIn, steps, 1, a);
        timeOnce(*plugin.type, steps, 1, b);
    }
    std::printf("point-mass, 1 thread, random actions, %lld steps x %d rounds (medians)\n", steps,
                rounds);
    std::printf("  simulator:    built in %.0f steps/s, plugin %.0f steps/s, plugin/built in %.3f\n",
                median(a.simulator), median(b.simulator), median(b.simulator) / median(a.simulator));
    std::printf("  product task: built in %.0f steps/s, plugin %.0f steps/s, plugin/built in %.3f\n",
                median(a.product), median(b.product), median(b.product) / median(a.product));
    return 0;
}
