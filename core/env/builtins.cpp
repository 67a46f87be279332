// The one list of built-in environments. A new built-in environment is a folder core/env/<name>/
// with its registration, and one line here.

#include "env/ctf/ctf_environment.h"
#include "env/ctf/ctf_hooks.h"
#include "env/ctf/ctf_policy.h"
#include "env/finite_mdp/finite_mdp_environment.h"
#include "env/navigation/navigation_environment.h"
#include "env/parking/parking_environment.h"
#include "policy/state_table.h"
#include "policy/weights_policy.h"
#include "registry.h"

namespace ltlens::env {

const std::vector<RegisteredType>& builtinEnvironments()
{
    // The first is the default of experiments that name no environment type.
    static const std::vector<RegisteredType> list = {
        {"ctf", &ctf::ctfType(), &ctf::ctfHooks(),
         {"map", "max_steps", "kill_probability", "red_policy"}, {"map"}, {"cells"}},
        {"parking", &parking::parkingType(), nullptr, {}, {}, {}},
        {"navigation", &navigation::navigationType(), nullptr, {}, {}, {}},
        {"finite-mdp", &finite_mdp::finiteMdpType(), nullptr, {"file"}, {"file"}, {}},
    };
    return list;
}

} // namespace ltlens::env

namespace ltlens::policy {

const std::vector<WeightsModelKind>& weightsModelKinds()
{
    static const std::vector<WeightsModelKind> kinds = {{"ctf-table", &parseCtfTableModel},
                                                                {kStateTableKind, &parseStateTableModel}};
    return kinds;
}

} // namespace ltlens::policy
