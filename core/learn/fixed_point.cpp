#include "fixed_point.h"

#include "util/errors.h"

#include <Eigen/Dense>
#include <deque>

namespace ltlens::learn {

FixedPointStats solveFixedPoint(Eigen::VectorXd& x, const Operator& T,
                                const FixedPointConfig& config, std::stop_token stop)
{
    FixedPointStats stats;
    const Eigen::Index n = x.size();
    Eigen::VectorXd g(n), f(n);
    T(x, g);
    ++stats.iterations;
    f = g - x;
    double residual = f.lpNorm<Eigen::Infinity>();
    std::deque<Eigen::VectorXd> dF, dG; // differences of residuals and of images
    Eigen::VectorXd xNext(n), gNext(n), fNext(n);
    const int memory = std::max(0, config.andersonMemory);

    while (residual > config.tolerance && stats.iterations < config.maxIterations) {
        if (stop.stop_requested())
            throw Cancelled();
        bool accelerated = false;
        // An accelerated step may need a second application of T (the safeguard), so it is only
        // tried while that still fits in maxIterations.
        if (memory > 0 && !dF.empty() && stats.iterations + 2 <= config.maxIterations) {
            const auto m = static_cast<Eigen::Index>(dF.size());
            Eigen::MatrixXd gram(m, m);
            Eigen::VectorXd rhs(m);
            for (Eigen::Index i = 0; i < m; ++i) {
                rhs(i) = dF[static_cast<size_t>(i)].dot(f);
                for (Eigen::Index j = 0; j <= i; ++j)
                    gram(i, j) = gram(j, i) =
                        dF[static_cast<size_t>(i)].dot(dF[static_cast<size_t>(j)]);
            }
            // A little Tikhonov regularisation keeps nearly collinear histories solvable.
            gram.diagonal().array() += 1e-12 * (gram.diagonal().maxCoeff() + 1e-300);
            const Eigen::VectorXd gamma = gram.ldlt().solve(rhs);
            if (gamma.allFinite()) {
                xNext = g;
                for (Eigen::Index i = 0; i < m; ++i)
                    xNext.noalias() -= gamma(i) * dG[static_cast<size_t>(i)];
                accelerated = true;
            }
        }
        if (!accelerated)
            xNext = g;
        T(xNext, gNext);
        ++stats.iterations;
        fNext = gNext - xNext;
        double nextResidual = fNext.lpNorm<Eigen::Infinity>();
        if (accelerated && !(nextResidual < residual)) {
            // Safeguard: fall back to the plain step from the current point.
            ++stats.restarts;
            dF.clear();
            dG.clear();
            xNext = g;
            T(xNext, gNext);
            ++stats.iterations;
            fNext = gNext - xNext;
            nextResidual = fNext.lpNorm<Eigen::Infinity>();
        }
        if (memory > 0) {
            dF.push_back(fNext - f);
            dG.push_back(gNext - g);
            if (static_cast<int>(dF.size()) > memory) {
                dF.pop_front();
                dG.pop_front();
            }
        }
        x.swap(xNext);
        g.swap(gNext);
        f.swap(fNext);
        residual = nextResidual;
    }
    x = g;
    stats.residual = residual;
    stats.converged = residual <= config.tolerance;
    return stats;
}

} // namespace ltlens::learn
