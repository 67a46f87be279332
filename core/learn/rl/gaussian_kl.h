#pragma once

#include <span>

namespace ltlens::learn {

// KL divergence D(p || q) of two diagonal Gaussians, in closed form, averaged over the action
// dimensions (the paper's per-dimension mean for continuous actions):
//   (1/d) sum_j [ log(s_qj / s_pj) + (s_pj^2 + (m_pj - m_qj)^2) / (2 s_qj^2) - 1/2 ]
// All spans have d entries; log-stds, not stds.
double gaussianKlPerDimension(std::span<const double> meanP, std::span<const double> logStdP,
                              std::span<const double> meanQ, std::span<const double> logStdQ);

} // namespace ltlens::learn
