#pragma once

#include "exact_hooks.h"

#include <ltlens/finite_model.h>

#include <string>

namespace ltlens::search {

// The exact path of an environment that gives a finite model (Environment::finiteModel): a
// plugin's, or any other without exact hooks of its own. Candidates are solved by soft value
// iteration on the generic product; a policy file target is read on every state through the
// model's observations, a spec target is solved the same way.
const ExactHooks& finiteModelHooks();

} // namespace ltlens::search
