#pragma once

#include "search/evaluation.h"
#include "search/state_captions.h"

#include <filesystem>
#include <string>
#include <vector>

namespace ltlens::store {

// The per-state numbers behind one candidate's wKL, one row per evaluated state, the largest
// contribution first (ties by state): rank, state, caption, weight, kl, contribution (weight *
// kl; they sum to the wKL), the robustness of each predicate ("rho <name>"), then the target's
// and the candidate's action distribution ("target <entry>", "candidate <entry>").
std::string statesCsv(const search::StateBreakdown& breakdown,
                      const search::StateCaptions& captions,
                      const std::vector<std::string>& predicateNames);

// InputError naming the file when it cannot be written.
void writeStatesCsv(const search::StateBreakdown& breakdown, const search::StateCaptions& captions,
                    const std::vector<std::string>& predicateNames,
                    const std::filesystem::path& file);

} // namespace ltlens::store
