// The one list of built-in environments. A new built-in environment is a folder core/env/<name>/
// with its registration, and one line here.

#include "env/navigation/navigation_environment.h"
#include "env/parking/parking_environment.h"
#include "registry.h"

namespace ltlens::env {

const std::vector<RegisteredType>& builtinEnvironments()
{
    static const std::vector<RegisteredType> list = {
        {"ctf", nullptr, true},
        {"parking", &parking::parkingType(), false},
        {"navigation", &navigation::navigationType(), false},
    };
    return list;
}

} // namespace ltlens::env
