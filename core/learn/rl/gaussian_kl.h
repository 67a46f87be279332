#pragma once

#include <span>

namespace ltlens::learn {

// KL divergence D(p || q) of two diagonal Gaussians, in closed form, averaged over the action
// dimensions (the paper's per-dimension mean for continuous actions):
//   (1/d) sum_j [ log(s_qj / s_pj) + (s_pj^2 + (m_pj - m_qj)^2) / (2 s_qj^2) - 1/2 ]
// All spans have d entries; log-stds, not stds.
double gaussianKlPerDimension(std::span<const double> meanP, std::span<const double> logStdP,
                              std::span<const double> meanQ, std::span<const double> logStdQ);

// The same for the actions an environment executes when it clips a Gaussian sample x to
// [lo, hi]: an atom of mass P(x <= lo) at lo, one of mass P(x >= hi) at hi, and the Gaussian
// density in between. In closed form with truncated-normal moments: the log density ratio is
// quadratic in x, so its integral over (lo, hi) needs the zeroth to second moments only. When
// both distributions sit well inside the bounds this equals gaussianKlPerDimension; when both
// push their means past a bound (the policy saturates the action) it goes to 0, as the
// executed actions agree, where the unclipped KL can be in the hundreds.
double clippedGaussianKlPerDimension(std::span<const double> meanP, std::span<const double> logStdP,
                                     std::span<const double> meanQ, std::span<const double> logStdQ,
                                     double lo = -1.0, double hi = 1.0);

} // namespace ltlens::learn
