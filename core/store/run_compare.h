#pragma once

// Runs of one experiment side by side (seeds, ablations, settings): their answers and plausible
// sets, how far their wKLs of the same candidates lie apart, and how alike their rankings are.

#include "run_result.h"

#include <string>
#include <vector>

namespace ltlens::store {

// Kendall's tau-b of two equally long lists of scores (ties counted as neither agreement nor
// disagreement, and corrected for); 1 for identical orders, -1 for reversed ones, NaN for fewer
// than two items or a list with every score tied.
double kendallTau(const std::vector<double>& a, const std::vector<double>& b);

struct RunPair {
    int first = 0, second = 0;   // indices into the compared runs
    int common = 0;              // candidates both evaluated
    double tau = 0.0;            // Kendall's tau-b of their wKLs on the common candidates
    double maxDifference = 0.0;  // largest |wKL_first - wKL_second| on them
    double meanDifference = 0.0; // mean |wKL_first - wKL_second|
    bool firstInSecond = false;  // the first run's answer is in the second's plausible set
    bool secondInFirst = false;
};

struct RunComparison {
    std::vector<RunPair> pairs;
};

// The plausible set of a run as keys (search::PlausibleSet: the near ties of the best wKL, or the
// candidates not significantly worse by their replicates); the answer when the set is empty.
std::vector<logic::CanonicalKey> plausibleSet(const RunResult& run);

RunComparison compareRuns(const std::vector<RunResult>& runs);

// The experiment settings in which `run` differs from `reference` (seeds, ablations, budgets):
// "path = value" with the resolved experiments' dotted JSON paths ("path unset" for a setting
// only `reference` has), sorted; the experiment's name is left out. Empty for one setting.
std::vector<std::string> settingDifferences(const RunResult& reference, const RunResult& run);

// One candidate across the compared runs.
struct CandidateAcrossRuns {
    logic::CanonicalKey key;
    logic::Explanation canonical;
    std::string spec;
    std::vector<double> wkl;     // per run, the score it ranks by; NaN where it did not evaluate it
    std::vector<bool> plausible; // per run: in that run's plausible set
    double meanWkl = 0.0;        // over the runs that evaluated it
    double spread = 0.0;         // the largest of those wKLs minus the smallest
};
// Every candidate some run evaluated, by mean wKL, then canonical string.
std::vector<CandidateAcrossRuns> candidatesAcrossRuns(const std::vector<RunResult>& runs);

// Empty when the runs explain the same target with the same predicates in the same environment,
// else what differs ("the predicates differ", "the environments differ").
std::string experimentDifference(const RunResult& a, const RunResult& b);

} // namespace ltlens::store
