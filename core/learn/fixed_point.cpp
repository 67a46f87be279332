#include "fixed_point.h"

#include "util/errors.h"

#include <Eigen/Dense>
#include <algorithm>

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
    stats.residuals.push_back(residual);
    const int memory = std::max(0, config.andersonMemory);
    // Differences of residuals and of images, oldest first, in ring buffers allocated once (a
    // fresh vector per iteration would cost a page fault per 4 KiB).
    Eigen::MatrixXd dF(n, memory), dG(n, memory);
    // Gram matrix of the dF columns by ring slot: only the newest column's products change from
    // one iteration to the next, so each iteration computes `history` of them, not all pairs.
    Eigen::MatrixXd gramBySlot(std::max(memory, 1), std::max(memory, 1));
    int history = 0, newest = -1;
    auto slot = [&](int i) {
        return static_cast<Eigen::Index>((newest - history + 1 + i + memory) % memory);
    };
    Eigen::VectorXd xNext(n), gNext(n), fNext(n);

    while (residual > config.tolerance && stats.iterations < config.maxIterations) {
        if (stop.stop_requested())
            throw Cancelled();
        bool accelerated = false;
        // An accelerated step may need a second application of T (the safeguard), so it is only
        // tried while that still fits in maxIterations.
        if (memory > 0 && history > 0 && stats.iterations + 2 <= config.maxIterations) {
            const auto m = static_cast<Eigen::Index>(history);
            Eigen::MatrixXd gram(m, m);
            Eigen::VectorXd rhs(m);
            for (Eigen::Index i = 0; i < m; ++i) {
                rhs(i) = dF.col(slot(static_cast<int>(i))).dot(f);
                for (Eigen::Index j = 0; j <= i; ++j)
                    gram(i, j) = gram(j, i) =
                        gramBySlot(slot(static_cast<int>(i)), slot(static_cast<int>(j)));
            }
            // A little Tikhonov regularisation keeps nearly collinear histories solvable.
            gram.diagonal().array() += 1e-12 * (gram.diagonal().maxCoeff() + 1e-300);
            const Eigen::VectorXd gamma = gram.ldlt().solve(rhs);
            if (gamma.allFinite()) {
                xNext = g;
                for (Eigen::Index i = 0; i < m; ++i)
                    xNext.noalias() -= gamma(i) * dG.col(slot(static_cast<int>(i)));
                accelerated = true;
            }
        }
        if (!accelerated)
            xNext = g;
        T(xNext, gNext);
        ++stats.iterations;
        fNext = gNext - xNext;
        double nextResidual = fNext.lpNorm<Eigen::Infinity>();
        stats.residuals.push_back(nextResidual);
        if (accelerated && !(nextResidual < residual)) {
            // Safeguard: fall back to the plain step from the current point.
            ++stats.restarts;
            history = 0;
            xNext = g;
            T(xNext, gNext);
            ++stats.iterations;
            fNext = gNext - xNext;
            nextResidual = fNext.lpNorm<Eigen::Infinity>();
            stats.residuals.push_back(nextResidual);
        }
        if (memory > 0) {
            newest = (newest + 1) % memory;
            dF.col(newest) = fNext - f;
            dG.col(newest) = gNext - g;
            history = std::min(history + 1, memory);
            // The products of the newest column with every column still in the history, in the
            // order a full recomputation would take them (older slot first), so that the Gram
            // matrix has the same bits either way.
            for (int i = 0; i < history; ++i) {
                const Eigen::Index other = slot(i);
                const double product = other == newest ? dF.col(newest).dot(dF.col(newest))
                                                       : dF.col(newest).dot(dF.col(other));
                gramBySlot(newest, other) = gramBySlot(other, newest) = product;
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
