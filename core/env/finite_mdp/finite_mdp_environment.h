#pragma once

#include <ltlens/environment.h>

namespace ltlens::env::finite_mdp {

// A finite MDP read from a file (docs/finite-mdp-format.md): the setting "file" names it. Its
// observation is the state's index, so table policies of it are read by state.
const EnvironmentType& finiteMdpType();

} // namespace ltlens::env::finite_mdp
