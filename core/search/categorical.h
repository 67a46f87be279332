#pragma once

#include <Eigen/Dense>

namespace ltlens::search {

// Discrete action distributions as rows of log-probabilities, shared by the exact and the
// sampled evaluators. Log-probabilities below kLogFloor count as kLogFloor (exp underflows).
inline constexpr double kLogFloor = -700.0;

// The entropy of row `s`, in nats.
double entropyOfRow(const Eigen::MatrixXd& logProbs, Eigen::Index s);

// D(p || q) of row `s`, in log space so tiny probabilities stay exact; never negative.
double categoricalKl(const Eigen::MatrixXd& lp, const Eigen::MatrixXd& lq, Eigen::Index s);

} // namespace ltlens::search
