#pragma once

#include <Eigen/Core>
#include <functional>
#include <stop_token>
#include <vector>

namespace ltlens::learn {

struct FixedPointConfig {
    double tolerance = 1e-10; // stop when the sup-norm residual |T(x) - x| is below this
    int maxIterations = 20000;
    int andersonMemory = 5; // 0: plain fixed-point iteration
};

struct FixedPointStats {
    int iterations = 0;  // applications of T
    double residual = 0; // sup-norm |T(x) - x| at the returned x
    bool converged = false;
    int restarts = 0; // safeguard restarts of the acceleration
    // Residual after each application of T, in order: the solver's convergence curve.
    std::vector<double> residuals;
};

using Operator = std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& tx)>;

// Solves x = T(x) for a contraction T, with type-II Anderson acceleration. Safeguard: an
// accelerated step whose residual is not below the last one is replaced by a plain step and the
// history is cleared, so the iteration never does worse than plain iteration by more than one
// extra application of T. On return x is the last T(x) computed. Throws ltlens::Cancelled when
// `stop` is requested.
FixedPointStats solveFixedPoint(Eigen::VectorXd& x, const Operator& T,
                                const FixedPointConfig& config, std::stop_token stop = {});

} // namespace ltlens::learn
