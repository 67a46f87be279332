#pragma once

#include <ltlens/finite_model.h>

#include <string>

namespace ltlens::env {

// InputError naming `where` (the environment) and the field or index for a model that is not
// one: sizes that disagree, probabilities that are negative, NaN or do not sum to 1 within 1e-9,
// successors out of range, a terminal state with outgoing mass, NaN features, an initial
// distribution that does not sum to 1.
void validateFiniteModel(const FiniteModel& model, int featureCount,
                         const std::string& where);

} // namespace ltlens::env
