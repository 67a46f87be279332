#pragma once

// The plausible set of a run: the candidates not significantly worse than the best, which is
// what an answer's uncertainty amounts to (docs/method.md, "Plausible sets").

#include "evaluation.h"
#include "replicate_statistics.h"

#include <vector>

namespace ltlens::search {

// The significance level of the replicate tests (family-wise, Holm-corrected).
inline constexpr double kPlausibleAlpha = 0.05;

enum class PlausibleRule {
    NearTies,  // one training per candidate, or exact learners: the near-tie band of the best
    Replicates // Welch's t on replicate wKLs against the lowest mean, Holm-corrected
};

struct PlausibleMember {
    CandidateEvaluation evaluation;
    ReplicateSummary replicates;
    // The one-sided Welch p-value of "worse than the reference" (NaN for the reference itself
    // and under the near-tie rule).
    double p = std::numeric_limits<double>::quiet_NaN();
};

struct PlausibleSet {
    PlausibleRule rule = PlausibleRule::NearTies;
    std::vector<PlausibleMember> members; // the reference (lowest mean, or the answer) first
    bool contains(const logic::CanonicalKey& key) const;
};

// Replicates when every candidate that passed the filter has two or more replicates; otherwise
// the near ties (`nearTies`, the answer first, as answerOf computes them).
PlausibleSet plausibleSetOf(const std::vector<CandidateEvaluation>& evaluations,
                            const std::vector<CandidateEvaluation>& nearTies);

const char* plausibleRuleName(PlausibleRule rule);

} // namespace ltlens::search
