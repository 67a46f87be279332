#pragma once

#include "env/navigation/navigation.h"
#include "rollout_evaluator.h"

#include <optional>
#include <string>
#include <vector>

namespace ltlens::learn {
class NavigationTask;
class NavigationEnv;
} // namespace ltlens::learn

namespace ltlens::search {

// Navigation as the rollout evaluator sees it (docs/environments/navigation.md). Candidates
// always learn from their automaton's reward; the non-LTL reward is for training targets.
struct NavigationWorld {
    using State = env::navigation::State;
    using Task = learn::NavigationTask;
    using Env = learn::NavigationEnv;
    static constexpr const char* kName = "navigation";
    static constexpr int kObservationSize = env::navigation::kObservationSize;
    static constexpr int kActionDim = env::navigation::kActionDim;

    static std::vector<std::string> actionNames() { return {"left wheel", "right wheel"}; }
    static Task task(const std::optional<logic::Explanation>& spec, const Experiment& experiment);
    static void encode(const State& s, std::span<float> obs);
    static double rhoG(const Task& task, const State& s);
    static void robustness(const Task& task, const State& s, std::span<double> rho);
    static bool envEnded(const Env& env); // a hazard entered or the goal circle reached
    static bool crashed(const Env& env);  // a hazard entered
    static bool arrived(const Env& env);  // the goal circle reached
    static std::string describe(const State& s);
    static env::Scene scene(const State& s);
};

using NavigationEvaluator = RolloutEvaluator<NavigationWorld>;
extern template class RolloutEvaluator<NavigationWorld>;

// Statistics of the policy's mean action on a navigation task (any reward kind).
RolloutEpisodes rollNavigationEpisodes(const policy::TorchScriptPolicy& policy,
                                       const learn::NavigationTask& task, int episodes,
                                       std::uint64_t seed);

} // namespace ltlens::search
