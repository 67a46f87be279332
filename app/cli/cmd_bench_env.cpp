// `ltlens-cli bench-env`: environment steps per second on one thread, without learning, for the
// figures in docs/performance.md. A benchmark: nothing here passes or fails.
#include "commands.h"
#include "env/parking/parking_sim.h"
#include "learn/rl/parking_task.h"
#include "logic/parser.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <array>
#include <chrono>
#include <cstdio>
#include <random>

namespace ltlens::cli {

namespace {

double secondsSince(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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
    cmd->add_option("env", o->env, "environment (parking)")->check(CLI::IsMember({"parking"}));
    cmd->add_option("--steps", o->steps, "policy steps to time")
        ->check(CLI::Range(1000LL, 1000000000LL));
    cmd->add_option("--seed", o->seed, "seed of the random actions and resets");
    return {cmd, [o]() {
                namespace ep = env::parking;
                std::mt19937_64 rng(o->seed);
                std::uniform_real_distribution<float> u(-1.0f, 1.0f);
                // The simulator alone: Box2D contacts and the bicycle model.
                ep::ParkingSim sim;
                ep::State s = sim.reset(rng);
                long long episodes = 0;
                auto start = std::chrono::steady_clock::now();
                for (long long k = 0; k < o->steps; ++k) {
                    const std::array<float, 2> a = {u(rng), u(rng)};
                    const auto r = sim.step(s, a, rng);
                    s = r.next;
                    if (r.crashed() || s.t >= ep::kMaxSteps) {
                        s = sim.reset(rng);
                        ++episodes;
                    }
                    if ((k & 0xffff) == 0 && stopToken().stop_requested())
                        throw Cancelled();
                }
                const double simSeconds = secondsSince(start);
                // The product task as learners step it: automaton, reward and observation too.
                const logic::PredicateSet predicates({{"psi_g", "d_ego_goal", 1.0, ""},
                                                      {"psi_o", "d_ego_other", 3.0, ""},
                                                      {"psi_w", "d_ego_wall", 4.0, ""}});
                automaton::RewardConfig reward;
                reward.kind = automaton::RewardConfig::Kind::Dense;
                const learn::ParkingTask task(
                    logic::parseExplanation("F(psi_g) & G(!psi_o & !psi_w)", predicates),
                    predicates, reward);
                auto env = task.makeEnv();
                std::array<float, ep::kObservationSize> obs{};
                env->reset(rng, obs);
                long long taskEpisodes = 0;
                start = std::chrono::steady_clock::now();
                for (long long k = 0; k < o->steps; ++k) {
                    const std::array<float, 2> a = {u(rng), u(rng)};
                    const auto r = env->step(a, rng, obs);
                    if (r.terminated || r.truncated) {
                        env->reset(rng, obs);
                        ++taskEpisodes;
                    }
                    if ((k & 0xffff) == 0 && stopToken().stop_requested())
                        throw Cancelled();
                }
                const double taskSeconds = secondsSince(start);
                const double n = static_cast<double>(o->steps);
                std::printf("parking, 1 thread, random actions, %lld policy steps (3 Box2D frames "
                            "each)\n",
                            o->steps);
                std::printf("  simulator:    %.0f steps/s (%.2f s, %lld episodes, %.0f frames/s)\n",
                            n / simSeconds, simSeconds, episodes, 3 * n / simSeconds);
                std::printf("  product task: %.0f steps/s (%.2f s, %lld episodes; automaton, "
                            "reward, observation)\n",
                            n / taskSeconds, taskSeconds, taskEpisodes);
                return 0;
            }};
}

} // namespace ltlens::cli
