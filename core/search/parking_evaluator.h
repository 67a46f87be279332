#pragma once

#include "env/parking/parking.h"
#include "rollout_evaluator.h"

#include <optional>
#include <string>
#include <vector>

namespace ltlens::learn {
class ParkingTask;
class ParkingEnv;
} // namespace ltlens::learn

namespace ltlens::search {

// Parking as the rollout evaluator sees it (docs/environments/parking.md).
struct ParkingWorld {
    using State = env::parking::State;
    using Task = learn::ParkingTask;
    using Env = learn::ParkingEnv;
    static constexpr const char* kName = "parking";
    static constexpr int kObservationSize = env::parking::kObservationSize;
    static constexpr int kActionDim = env::parking::kActionDim;

    static std::vector<std::string> actionNames() { return {"acceleration", "steering"}; }
    // The product task of `spec` (none: the automaton stays pending) with the experiment's
    // predicates and reward.
    static Task task(const std::optional<logic::Explanation>& spec, const Experiment& experiment);
    static void encode(const State& s, std::span<float> obs); // automaton state 0
    static double rhoG(const Task& task, const State& s);
    static void robustness(const Task& task, const State& s, std::span<double> rho);
    static bool envEnded(const Env& env); // a crash
    static bool crashed(const Env& env);
    static bool arrived(const Env&) { return false; } // parking's goal is the automaton's
    static std::string describe(const State& s);
    static env::Scene scene(const State& s);
};

using ParkingEvaluator = RolloutEvaluator<ParkingWorld>;
extern template class RolloutEvaluator<ParkingWorld>;

// Statistics of the policy's mean action on a parking product task.
RolloutEpisodes rollParkingEpisodes(const policy::TorchScriptPolicy& policy,
                                    const learn::ParkingTask& task, int episodes,
                                    std::uint64_t seed);

} // namespace ltlens::search
