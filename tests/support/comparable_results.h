#pragma once
// results.json without what legitimately differs between processes that computed the same run:
// the wall time and the time each evaluation took where it was computed.
#include <nlohmann/json.hpp>

namespace ltlens::testing {

inline nlohmann::json withoutTimes(nlohmann::json j)
{
    j.erase("timing");
    const auto strip = [](nlohmann::json& e) {
        for (const char* k : {"seconds", "solve_seconds", "return_seconds", "kl_seconds"})
            e.erase(k);
    };
    for (auto& e : j["evaluations"])
        strip(e);
    if (j["best"].is_object())
        strip(j["best"]);
    return j;
}

} // namespace ltlens::testing
