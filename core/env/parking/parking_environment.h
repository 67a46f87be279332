#pragma once

#include "parking.h"

#include <ltlens/environment.h>

#include <memory>
#include <span>
#include <vector>

namespace ltlens::env::parking {

// Parking as an ltlens environment (docs/environments/parking.md). Its settings are the lot's
// layout (parking_settings.h); without them it is the paper's.
const EnvironmentType& parkingType();
std::shared_ptr<const Environment> makeParkingEnvironment(const nlohmann::json& settings = {});

// A state as the numbers Simulator::saveState writes, and back.
std::vector<double> stateVector(const State& s);
State stateFromVector(std::span<const double> v);

} // namespace ltlens::env::parking
