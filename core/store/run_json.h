#pragma once

#include "search/evaluation.h"
#include "search/local_search.h"
#include "search/search_runner.h"

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ltlens::store {

// The JSON forms of evaluations, search traces and landscapes: the same objects in results.json
// and in the run store, written and read by one piece of code.

nlohmann::json evaluationJson(const search::CandidateEvaluation& e,
                              const std::vector<std::string>& names);
// Adds replicate_wkl, replicate_entropy and kept_replicate when `e` has several replicates.
void addReplicates(nlohmann::json& out, const search::CandidateEvaluation& e);
// InputError naming `where` and the field when a value is missing or of the wrong type.
search::CandidateEvaluation evaluationFromJson(const nlohmann::json& j,
                                               const std::vector<std::string>& names,
                                               const std::string& where);

// Resolves a candidate of a trace to its evaluation; nullptr when it is not known.
using EvaluationLookup =
    std::function<const search::CandidateEvaluation*(const logic::CanonicalKey&)>;
// `lookup` must know every candidate of the trace's steps and its best.
nlohmann::json traceJson(const search::SearchTrace& t, const EvaluationLookup& lookup,
                         const std::vector<std::string>& names, int spaceClasses,
                         const std::optional<logic::CanonicalKey>& target);
search::SearchTrace traceFromJson(const nlohmann::json& j, const std::vector<std::string>& names,
                                  const std::string& where);

nlohmann::json landscapeJson(const search::Landscape& l);
// The best candidate is not part of the JSON; the caller sets it from the evaluations.
search::Landscape landscapeFromJson(const nlohmann::json& j, const std::vector<std::string>& names,
                                    const std::string& where);

} // namespace ltlens::store
