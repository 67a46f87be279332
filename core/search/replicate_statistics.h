#pragma once

// How sure an RL answer is: RL candidates' wKLs vary with the learner seed about as much as
// neighbouring formulas differ, so a candidate trained N_rep times carries the mean of its
// replicates' wKLs and that mean's standard error, and candidates are compared by Welch's t test
// on them (docs/method.md, "Plausible sets").

#include "evaluation.h"

namespace ltlens::search {

struct ReplicateSummary {
    int count = 1;      // replicates (1: one training, no spread known)
    double mean = 0.0;  // of the replicates' wKLs (the wKL itself with one)
    double standardError = std::numeric_limits<double>::quiet_NaN(); // sd / sqrt(count), count >= 2
    bool hasSpread() const { return count >= 2; }
};

ReplicateSummary replicateSummary(const CandidateEvaluation& e);

// P(T > t) for Student's t with `dof` degrees of freedom (dof > 0, may be fractional).
double studentUpperTail(double t, double dof);

// One-sided Welch test of "b's mean wKL is larger than a's": the p-value (small: b is
// significantly worse). Both need count >= 2. With no spread at all it is 0 when b's mean is
// larger and 1 otherwise.
double welchWorseP(const ReplicateSummary& a, const ReplicateSummary& b);

} // namespace ltlens::search
