#pragma once

#include "parking.h"

#include <nlohmann/json.hpp>

namespace ltlens::env::parking {

// The lot from the environment's settings (docs/environments/parking.md): an object with
// "spots", "goal_spot", "walls", "start" and "other_car", each optional, and missing fields take
// the paper's values. Anything wrong throws SettingsError naming the field by its path
// ("start.x: ..."), which the experiment loader quotes after the file and
// "environment.settings".
Layout readLayout(const nlohmann::json& settings);

// Every setting of the lot, defaults filled in: readLayout(layoutJson(lot)) is lot again.
nlohmann::json layoutJson(const Layout& lot);

} // namespace ltlens::env::parking
