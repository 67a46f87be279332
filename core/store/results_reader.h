#pragma once

#include "run_result.h"

#include <filesystem>

namespace ltlens::store {

// Reads a results.json written by writeRunFiles back into a RunResult (evaluations, searches,
// answer, target), without recomputing anything. InputError naming the file and field when it
// is not an ltlens results file.
RunResult readResultsJson(const std::filesystem::path& file);

// Whether a JSON file is a results file (as opposed to an experiment).
bool isResultsFile(const std::filesystem::path& file);

} // namespace ltlens::store
