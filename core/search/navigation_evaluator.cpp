#include "navigation_evaluator.h"

#include "learn/rl/navigation_task.h"
#include "rollout_evaluator_impl.h"

#include <cmath>
#include <cstdio>

namespace ltlens::search {

namespace en = env::navigation;

NavigationWorld::Task NavigationWorld::task(const std::optional<logic::Explanation>& spec,
                                            const Experiment& experiment)
{
    return Task(spec, experiment.predicates, experiment.reward);
}

void NavigationWorld::encode(const State& s, std::span<float> obs)
{
    en::encodeObservation(s, obs);
}

double NavigationWorld::rhoG(const Task& task, const State& s)
{
    return task.partRobustness(en::featuresOf(s)).second;
}

void NavigationWorld::robustness(const Task& task, const State& s, std::span<double> rho)
{
    task.robustness(en::featuresOf(s), rho);
}

bool NavigationWorld::envEnded(const Env& env)
{
    return env.enteredHazard() || env.reachedGoal();
}

bool NavigationWorld::crashed(const Env& env)
{
    return env.enteredHazard();
}

bool NavigationWorld::arrived(const Env& env)
{
    return env.reachedGoal();
}

std::string NavigationWorld::describe(const State& s)
{
    const double speed = std::hypot(s.robot.vx, s.robot.vy);
    const double goal = en::featuresOf(s).robotGoal;
    char buf[96];
    std::snprintf(buf, sizeof buf, "robot (%.2f, %.2f) %.2f m/s, goal %.2f m", s.robot.x, s.robot.y,
                  speed, goal);
    return buf;
}

env::Scene NavigationWorld::scene(const State& s)
{
    return en::sceneOf(s);
}

template class RolloutEvaluator<NavigationWorld>;

RolloutEpisodes rollNavigationEpisodes(const policy::TorchScriptPolicy& policy,
                                       const learn::NavigationTask& task, int episodes,
                                       std::uint64_t seed)
{
    return rollEpisodes<NavigationWorld>(policy, task, episodes, seed);
}

} // namespace ltlens::search
