#pragma once

#include "run_setup.h"

#include <functional>
#include <string>
#include <vector>

namespace ltlens::search {

// What the explorer's states table and the states export show beside a breakdown, for any
// environment: a one-line caption per state, the predicates' robustness there, and the names of
// the entries of a state's action distribution.
struct StateCaptions {
    std::function<std::string(int state)> describe;
    std::function<double(int state, int predicate)> robustness;
    // Discrete actions: one probability per action ("stay", "left", ...). Box actions:
    // the Gaussian as "mean <action>"... then "log_std <action>"...
    std::vector<std::string> distributionEntries;
};

// Computed on demand per state (an exact model's 18k states are never captioned at once).
// InputError when the setup has no evaluator to describe.
StateCaptions stateCaptions(const RunSetup& setup, int predicateCount);

} // namespace ltlens::search
