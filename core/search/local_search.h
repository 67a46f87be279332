#pragma once

#include "evaluation.h"
#include "logic/explanation.h"

#include <functional>
#include <optional>
#include <stop_token>
#include <vector>

namespace ltlens::search {

enum class StepKind { Neighbourhood, Expansion, Extension };
const char* toString(StepKind kind);

// One evaluated batch of a search: the neighbourhood of `node` (node included), its expansion
// set, or an extension step's neighbourhood.
struct StepRecord {
    int iteration = 0; // outer-loop iteration (1-based), as in the paper's Algorithm 1
    StepKind kind = StepKind::Neighbourhood;
    logic::Explanation node;
    std::vector<logic::CanonicalKey> candidates;
};

struct SearchTrace {
    int start = 0;
    logic::Explanation startNode;
    std::vector<StepRecord> steps;
    std::vector<logic::Explanation> path;    // the nodes the search stood on, start first
    logic::Explanation final;                // where Algorithm 1 stopped
    std::optional<logic::CanonicalKey> best; // best-so-far among candidates that passed the filter
    double bestUtility = 0.0;
    int evaluated = 0; // distinct candidates this start looked at (cache hits included)
    int iterations = 0;
};

struct LocalSearchOptions {
    logic::SpaceOptions space;
    int maxSteps = 10;      // N_max
    int extensionSteps = 3; // N_ext
    bool expansion = true;
};

// Evaluates a batch (in order); implementations may run it in parallel and cache. `node`: the
// candidate whose neighbourhood the batch is (it may be in the batch), from whose solution the
// batch's solves may start.
using BatchEvaluator = std::function<std::vector<CandidateEvaluation>(
    const std::vector<logic::Explanation>&, const logic::Explanation& node, std::stop_token)>;
using StepListener = std::function<void(const SearchTrace&, const StepRecord&)>;

// The paper's Algorithms 1 and 2 for one start: evaluate N(phi) and phi; when phi is best, the
// expansion set too; when phi is still best, the extension: the neighbourhoods of the next
// N_ext best candidates, moving to the first whose best beats phi; stop at a local optimum, when
// nothing passes the filter, or after N_max iterations. Ties in utility break by the canonical
// string, so the outcome is deterministic.
SearchTrace runLocalSearch(int startIndex, const logic::Explanation& start,
                           const LocalSearchOptions& options, const BatchEvaluator& evaluate,
                           const StepListener& onStep = {}, std::stop_token stop = {});

// Orders by utility (best first) then canonical string.
bool betterCandidate(const CandidateEvaluation& a, const CandidateEvaluation& b);

} // namespace ltlens::search
