#pragma once

#include <ltlens/scene.h>

#include <span>
#include <string>
#include <vector>

namespace ltlens::search {

// What the explorer's states table, scene and distribution view, and the states export, show of
// an evaluated state, whatever the environment: states are the indices a breakdown lists (an
// exact model's states, or the states sampled from the target's rollouts).
class StateViews {
public:
    virtual ~StateViews() = default;
    // A one-line caption of state `s` (positions, speed) for the states table.
    virtual std::string describeState(int s) const = 0;
    virtual env::Scene sceneOfState(int s) const = 0;
    // The predicates' robustness at state `s`, in the predicate set's order.
    virtual void predicateRobustness(int s, std::span<double> rho) const = 0;
    // One per action (discrete) or action dimension (box).
    virtual std::vector<std::string> actionNames() const = 0;
    // Discrete actions: breakdowns hold probabilities per action; box actions hold Gaussians as
    // (mean..., log-std...).
    virtual bool discreteActions() const = 0;
};

} // namespace ltlens::search
