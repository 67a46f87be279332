#pragma once

#include "navigation.h"

#include <ltlens/environment.h>

#include <memory>
#include <span>
#include <vector>

namespace ltlens::env::navigation {

// Navigation as an ltlens environment (docs/environments/navigation.md). A new random layout
// every episode by default; the settings layout_seed, goal, hazards and vase fix it. Its own
// reward, "goal-progress", is the paper's non-LTL target: metres of progress towards the goal per
// step, +1 at the goal, -1 for entering a hazard.
const EnvironmentType& navigationType();
std::shared_ptr<const Environment> makeNavigationEnvironment(const nlohmann::json& settings = {});

// A state as the numbers Simulator::saveState writes, and back.
std::vector<double> stateVector(const State& s);
State stateFromVector(std::span<const double> v);

} // namespace ltlens::env::navigation
