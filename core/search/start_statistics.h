#pragma once

// What a multi-start search's starts say about its answer (docs/method.md, "Choosing the
// search"): how many starts ended at the answer, and an estimate of the chance that a further
// start would end at an end point none has reached yet, where a better formula could be.

#include "local_search.h"
#include "search_runner.h"

#include <vector>

namespace ltlens::search {

struct StartStatistics {
    int starts = 0;
    int atAnswer = 0;      // starts whose best is the answer or an exact twin of it
    int endPoints = 0;     // distinct end points
    int singletons = 0;    // end points reached by exactly one start
    double missEstimate = 0.0; // Good-Turing: singletons / starts; 0 without starts
};

// `evaluations` must hold every start's best (a run's ranked evaluations do).
StartStatistics startStatistics(const std::vector<SearchTrace>& searches, const Answer& answer,
                                const std::vector<CandidateEvaluation>& evaluations);

} // namespace ltlens::search
