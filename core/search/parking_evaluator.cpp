#include "parking_evaluator.h"

#include "learn/rl/parking_task.h"
#include "rollout_evaluator_impl.h"

#include <cstdio>

namespace ltlens::search {

ParkingWorld::Task ParkingWorld::task(const std::optional<logic::Explanation>& spec,
                                      const Experiment& experiment)
{
    return Task(spec, experiment.predicates, experiment.reward);
}

void ParkingWorld::encode(const State& s, std::span<float> obs)
{
    env::parking::encodeObservation(s, 0.0, obs);
}

double ParkingWorld::rhoG(const Task& task, const State& s)
{
    return task.partRobustness(s).second;
}

void ParkingWorld::robustness(const Task& task, const State& s, std::span<double> rho)
{
    task.robustness(s, rho);
}

bool ParkingWorld::envEnded(const Env& env)
{
    return env.crashed();
}

bool ParkingWorld::crashed(const Env& env)
{
    return env.crashed();
}

std::string ParkingWorld::describe(const State& s)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "ego (%.1f, %.1f) %.1f m/s", s.ego.x, s.ego.y, s.ego.speed);
    return buf;
}

env::Scene ParkingWorld::scene(const State& s)
{
    return env::parking::sceneOf(s);
}

template class RolloutEvaluator<ParkingWorld>;

RolloutEpisodes rollParkingEpisodes(const policy::TorchScriptPolicy& policy,
                                    const learn::ParkingTask& task, int episodes,
                                    std::uint64_t seed)
{
    return rollEpisodes<ParkingWorld>(policy, task, episodes, seed);
}

} // namespace ltlens::search
