#pragma once

#include "search/exact_hooks.h"

namespace ltlens::env::ctf {

// Capture-the-flag's exact path for the search layer: the run's setup on the enumerated model,
// train-target with soft value iteration (or an RL learner judged on every state) and the
// learner benchmark.
const search::ExactHooks& ctfHooks();

} // namespace ltlens::env::ctf
