#pragma once

#include "rl_task.h"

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

// A task's input features of observations (rows), computed by the TorchScript source the
// learner trains with and writes into its policy files.
Eigen::MatrixXd computeInputFeatures(const InputFeatures& features, const Eigen::MatrixXd& obs);

} // namespace ltlens::learn
