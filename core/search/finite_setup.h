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

// InputError naming `where` (the environment) and the field or index for a model that is not
// one: sizes that disagree, probabilities that are negative, NaN or do not sum to 1 within 1e-9,
// successors out of range, a terminal state with outgoing mass, NaN features, an initial
// distribution that does not sum to 1.
void validateFiniteModel(const env::FiniteModel& model, int featureCount,
                         const std::string& where);

} // namespace ltlens::search
