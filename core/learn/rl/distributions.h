#pragma once

#include <Eigen/Core>

namespace ltlens::learn {

// The action distributions of the RL learners, computed by the same torch code the learners
// train with (exposed for tests and for evaluating Gaussian policies). Rows are samples,
// columns action dimensions; results are per row.
Eigen::VectorXd gaussianLogProb(const Eigen::MatrixXd& mean, const Eigen::MatrixXd& logStd,
                                const Eigen::MatrixXd& x);
Eigen::VectorXd gaussianEntropy(const Eigen::MatrixXd& logStd);
// log-density of a = tanh(u) for u ~ N(mean, std), given u.
Eigen::VectorXd squashedGaussianLogProb(const Eigen::MatrixXd& mean, const Eigen::MatrixXd& logStd,
                                        const Eigen::MatrixXd& u);
Eigen::VectorXd categoricalEntropy(const Eigen::MatrixXd& logits);

} // namespace ltlens::learn
