#pragma once

#include "logic/predicate.h"

#include <string>
#include <vector>

namespace ltlens::learn {

// For each predicate, the index of its feature in an environment's feature names. InputError
// for more than 32 predicates, or naming the predicate whose feature `environment` lacks.
std::vector<int> featureIndices(const logic::PredicateSet& predicates,
                                const std::vector<std::string>& featureNames,
                                const std::string& environment);

} // namespace ltlens::learn
