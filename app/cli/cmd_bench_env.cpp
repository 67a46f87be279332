// `ltlens-cli bench-env`: environment steps per second on one thread, without learning, for the
// figures in docs/performance.md. A benchmark: nothing here passes or fails.
#include "commands.h"
#include "env/navigation/navigation_sim.h"
#include "env/parking/parking_sim.h"
#include "learn/rl/navigation_task.h"
#include "learn/rl/parking_task.h"
#include "logic/parser.h"
#include "run_common.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <array>
#include <chrono>
#include <cstdio>
#include <random>

namespace ltlens::cli {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

void checkStop(long long k)
{
    if ((k & 0xffff) == 0 && stopToken().stop_requested())
        throw Cancelled();
}

// Steps a product task with random actions; returns the seconds and counts the episodes.
double timeTask(const learn::RlTask& task, long long steps, std::mt19937_64& rng,
                long long& episodes)
{
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    auto env = task.makeEnv();
    std::vector<float> obs(static_cast<size_t>(task.obsDim()));
    env->reset(rng, obs);
    const auto start = Clock::now();
    for (long long k = 0; k < steps; ++k) {
        const std::array<float, 2> a = {u(rng), u(rng)};
        const auto r = env->step(a, rng, obs);
        if (r.terminated || r.truncated) {
            env->reset(rng, obs);
            ++episodes;
        }
        checkStop(k);
    }
    return secondsSince(start);
}

automaton::RewardConfig denseReward()
{
    automaton::RewardConfig reward;
    reward.kind = automaton::RewardConfig::Kind::Dense;
    return reward;
}

void benchParking(long long steps, std::mt19937_64& rng)
{
    namespace ep = env::parking;
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    // The simulator alone: Box2D contacts and the bicycle model.
    ep::ParkingSim sim;
    ep::State s = sim.reset(rng);
    long long episodes = 0;
    const auto start = Clock::now();
    for (long long k = 0; k < steps; ++k) {
        const std::array<float, 2> a = {u(rng), u(rng)};
        const auto r = sim.step(s, a, rng);
        s = r.next;
        if (r.crashed() || s.t >= ep::kMaxSteps) {
            s = sim.reset(rng);
            ++episodes;
        }
        checkStop(k);
    }
    const double simSeconds = secondsSince(start);
    // The product task as learners step it: automaton, reward and observation too.
    const logic::PredicateSet predicates({{"psi_g", "d_ego_goal", 1.0, ""},
                                          {"psi_o", "d_ego_other", 3.0, ""},
                                          {"psi_w", "d_ego_wall", 4.0, ""}});
    const learn::ParkingTask task(
        logic::parseExplanation("F(psi_g) & G(!psi_o & !psi_w)", predicates), predicates,
        denseReward());
    long long taskEpisodes = 0;
    const double taskSeconds = timeTask(task, steps, rng, taskEpisodes);
    const double n = static_cast<double>(steps);
    std::printf("parking, 1 thread, random actions, %lld policy steps (3 Box2D frames each)\n",
                steps);
    std::printf("  simulator:    %.0f steps/s (%.2f s, %lld episodes, %.0f frames/s)\n",
                n / simSeconds, simSeconds, episodes, 3 * n / simSeconds);
    std::printf("  product task: %.0f steps/s (%.2f s, %lld episodes; automaton, reward, "
                "observation)\n",
                n / taskSeconds, taskSeconds, taskEpisodes);
}

void benchNavigation(long long steps, std::mt19937_64& rng)
{
    namespace en = env::navigation;
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    // The simulator alone: Box2D (car, vase, walls) and the hazard and goal checks.
    en::NavigationSim sim;
    sim.reset(rng);
    long long episodes = 0;
    const auto start = Clock::now();
    for (long long k = 0; k < steps; ++k) {
        const std::array<float, 2> a = {u(rng), u(rng)};
        const auto r = sim.step(a);
        if (r.hazard || r.goal || sim.state().t >= en::kMaxSteps) {
            sim.reset(rng);
            ++episodes;
        }
        checkStop(k);
    }
    const double simSeconds = secondsSince(start);
    const logic::PredicateSet predicates({{"psi_gl", "d_robot_goal", 0.3, ""},
                                          {"psi_hz", "d_robot_hazards", 0.2, ""},
                                          {"psi_vs", "d_robot_vase", 0.1, ""}});
    const learn::NavigationTask task(
        logic::parseExplanation("F(psi_gl) & G(!psi_hz & !psi_vs)", predicates), predicates,
        denseReward());
    long long taskEpisodes = 0;
    const double taskSeconds = timeTask(task, steps, rng, taskEpisodes);
    const double n = static_cast<double>(steps);
    std::printf("navigation, 1 thread, random actions, %lld policy steps (%d Box2D steps each)\n",
                steps, en::kSubsteps);
    std::printf("  simulator:    %.0f steps/s (%.2f s, %lld episodes)\n", n / simSeconds,
                simSeconds, episodes);
    std::printf("  product task: %.0f steps/s (%.2f s, %lld episodes; automaton, reward, "
                "observation with three lidars)\n",
                n / taskSeconds, taskSeconds, taskEpisodes);
}

} // namespace

Command addBenchEnvCommand(CLI::App& app)
{
    struct Options {
        std::string env = "parking";
        long long steps = 1000000;
        std::uint64_t seed = 1;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "bench-env", "Environment steps per second on one thread, with random actions");
    cmd->add_option("env", o->env, "environment (parking, navigation)")
        ->check(CLI::IsMember({"parking", "navigation"}));
    cmd->add_option("--steps", o->steps, "policy steps to time")
        ->check(CLI::Range(1000LL, 1000000000LL));
    cmd->add_option("--seed", o->seed, "seed of the random actions and resets")
        ->check(seedRange()); // an unsigned option would take -5 as 2^64 - 5
    return {cmd, [o]() {
                std::mt19937_64 rng(o->seed);
                if (o->env == "navigation")
                    benchNavigation(o->steps, rng);
                else
                    benchParking(o->steps, rng);
                return 0;
            }};
}

} // namespace ltlens::cli
