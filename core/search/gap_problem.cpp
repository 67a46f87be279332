#include "gap_problem.h"

#include "util/errors.h"

#include <algorithm>
#include <cmath>

namespace ltlens::search {
namespace {

// The gap's first two derivatives in beta; the fit needs no more than these. Per state the slope
// is E_improved[Q_r] - E_target[Q_r] and the curvature Var_improved[Q_r]. Column by column, so
// that Eigen vectorises the exponentials.
struct GapSlope {
    double slope = 0.0, curvature = 0.0;
};

GapSlope slopeAt(const GapProblem& p, double beta)
{
    const Eigen::Index atoms = p.qReward.cols();
    const Eigen::ArrayXXd z = beta * p.qReward + p.offset;
    Eigen::ArrayXd zMax = z.col(0);
    for (Eigen::Index a = 1; a < atoms; ++a)
        zMax = zMax.max(z.col(a));
    Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(z.rows());
    Eigen::ArrayXd sumR = sum, sumR2 = sum;
    for (Eigen::Index a = 0; a < atoms; ++a) {
        const Eigen::ArrayXd e = (z.col(a) - zMax).exp();
        sum += e;
        sumR += e * p.qReward.col(a);
        sumR2 += e * p.qReward.col(a) * p.qReward.col(a);
    }
    const Eigen::ArrayXd meanR = sumR / sum;
    GapSlope out;
    out.slope = (p.weight * (meanR - p.targetMeanReward)).sum();
    out.curvature = (p.weight * (sumR2 / sum - meanR * meanR).max(0.0)).sum();
    return out;
}

Eigen::ArrayXd logSumExp(const Eigen::ArrayXXd& z)
{
    Eigen::ArrayXd zMax = z.col(0);
    for (Eigen::Index a = 1; a < z.cols(); ++a)
        zMax = zMax.max(z.col(a));
    Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(z.rows());
    for (Eigen::Index a = 0; a < z.cols(); ++a)
        sum += (z.col(a) - zMax).exp();
    return zMax + sum.log();
}

} // namespace

// Brackets the slope's sign change by factors of 4 from the start, then takes Newton steps,
// replaced by a geometric bisection whenever they leave the bracket.
double fittedGapBeta(const GapProblem& problem, double startBeta, std::stop_token stop)
{
    const double betaMin = 1.0 / kMaxGapTemperature, betaMax = 1.0 / kMinGapTemperature;
    double beta = std::clamp(startBeta, betaMin, betaMax);
    GapSlope g = slopeAt(problem, beta);
    if (g.slope == 0.0)
        return beta;
    double lo = beta, hi = beta, slope = g.slope;
    if (slope < 0.0) { // the gap still falls: colder
        while (slope < 0.0 && hi < betaMax) {
            lo = hi;
            hi = std::min(hi * 4.0, betaMax);
            slope = slopeAt(problem, hi).slope;
        }
        if (slope < 0.0)
            return betaMax;
    } else {
        while (slope > 0.0 && lo > betaMin) {
            hi = lo;
            lo = std::max(lo / 4.0, betaMin);
            slope = slopeAt(problem, lo).slope;
        }
        if (slope > 0.0)
            return betaMin;
    }
    beta = std::sqrt(lo * hi);
    for (int iteration = 0; iteration < 100 && hi / lo > 1.0 + 1e-12; ++iteration) {
        if (stop.stop_requested())
            throw Cancelled();
        g = slopeAt(problem, beta);
        if (g.slope == 0.0)
            break;
        (g.slope < 0.0 ? lo : hi) = beta;
        const double newton = g.curvature > 0.0 ? beta - g.slope / g.curvature : -1.0;
        const double next = newton > lo && newton < hi ? newton : std::sqrt(lo * hi);
        if (std::abs(next - beta) <= 1e-12 * beta)
            break;
        beta = next;
    }
    return beta;
}

Eigen::ArrayXd gapTerms(const GapProblem& p, double beta)
{
    return p.constant - beta * p.targetMeanReward - p.targetMeanOffset +
           logSumExp(beta * p.qReward + p.offset);
}

Eigen::ArrayXXd improvedLogWeights(const GapProblem& p, double beta)
{
    Eigen::ArrayXXd z = beta * p.qReward + p.offset;
    const Eigen::ArrayXd lse = logSumExp(z);
    for (Eigen::Index a = 0; a < z.cols(); ++a)
        z.col(a) -= lse;
    return z;
}

} // namespace ltlens::search
