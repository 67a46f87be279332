#include "optimality_gap.h"

#include "categorical.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ltlens::search {
namespace {

// The gap's first two derivatives in beta = 1/tau; the fit needs no more than these.
struct GapSlope {
    double slope = 0.0, curvature = 0.0;
};

// The gap's terms on the evaluation states, gathered once: per state, KL(p || q) with
// q = softmax(z), z = beta r + k, is sum_a p_a log p_a - sum_a p_a z_a + lse(z); its slope in beta
// is E_q[r] - E_p[r] and its curvature Var_q[r]. Column by column, so that Eigen vectorises the
// exponentials.
class GapFunction {
public:
    GapFunction(const OptimalityGapInputs& in, const Eigen::MatrixXd& qReward,
                const Eigen::MatrixXd& qRegulariser)
    {
        const auto n = static_cast<Eigen::Index>(in.states.size());
        const Eigen::Index A = qReward.cols();
        m_r.resize(n, A);
        m_k.resize(n, A);
        m_targetMeanR.setZero(n);
        m_weight.resize(n);
        for (Eigen::Index i = 0; i < n; ++i) {
            const int s = in.states[static_cast<size_t>(i)];
            m_weight(i) = in.weights[static_cast<size_t>(i)];
            for (Eigen::Index a = 0; a < A; ++a) {
                m_r(i, a) = qReward(s, a);
                m_k(i, a) = qRegulariser(s, a);
                m_targetMeanR(i) +=
                    std::exp(std::max(in.targetLogPolicy(s, a), kLogFloor)) * qReward(s, a);
            }
        }
    }

    GapSlope at(double beta) const
    {
        const Eigen::Index A = m_r.cols();
        const Eigen::ArrayXXd z = beta * m_r + m_k;
        Eigen::ArrayXd zMax = z.col(0);
        for (Eigen::Index a = 1; a < A; ++a)
            zMax = zMax.max(z.col(a));
        Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(z.rows());
        Eigen::ArrayXd sumR = sum, sumR2 = sum;
        for (Eigen::Index a = 0; a < A; ++a) {
            const Eigen::ArrayXd e = (z.col(a) - zMax).exp();
            sum += e;
            sumR += e * m_r.col(a);
            sumR2 += e * m_r.col(a) * m_r.col(a);
        }
        const Eigen::ArrayXd meanR = sumR / sum;
        GapSlope out;
        out.slope = (m_weight * (meanR - m_targetMeanR)).sum();
        out.curvature = (m_weight * (sumR2 / sum - meanR * meanR).max(0.0)).sum();
        return out;
    }

private:
    Eigen::ArrayXXd m_r, m_k;     // Q_r and Q_k on the evaluation states
    Eigen::ArrayXd m_targetMeanR; // E_target[Q_r] per evaluation state
    Eigen::ArrayXd m_weight;
};

// The minimiser of the convex gap over beta in [1/kMaxGapTemperature, 1/kMinGapTemperature]:
// bracket the slope's sign change by factors of 4 from the start, then Newton steps, replaced by
// a geometric bisection whenever they leave the bracket.
double fittedBeta(const GapFunction& f, double start, std::stop_token stop)
{
    const double betaMin = 1.0 / kMaxGapTemperature, betaMax = 1.0 / kMinGapTemperature;
    double beta = std::clamp(start, betaMin, betaMax);
    GapSlope g = f.at(beta);
    if (g.slope == 0.0)
        return beta;
    double lo = beta, hi = beta, slope = g.slope;
    if (slope < 0.0) { // the gap still falls: colder
        while (slope < 0.0 && hi < betaMax) {
            lo = hi;
            hi = std::min(hi * 4.0, betaMax);
            slope = f.at(hi).slope;
        }
        if (slope < 0.0)
            return betaMax;
    } else {
        while (slope > 0.0 && lo > betaMin) {
            hi = lo;
            lo = std::max(lo / 4.0, betaMin);
            slope = f.at(lo).slope;
        }
        if (slope > 0.0)
            return betaMin;
    }
    beta = std::sqrt(lo * hi);
    for (int iteration = 0; iteration < 100 && hi / lo > 1.0 + 1e-12; ++iteration) {
        if (stop.stop_requested())
            throw Cancelled();
        g = f.at(beta);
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

} // namespace

OptimalityGap optimalityGap(const OptimalityGapInputs& in, std::stop_token stop)
{
    const learn::ExactProduct& product = in.product;
    const Eigen::Index S = product.stateCount(), A = product.actionCount();
    const Eigen::MatrixXd policy = in.targetLogPolicy.array().max(kLogFloor).exp().matrix();
    // What a visit of s pays to the regulariser: the target's KL to the uniform policy there.
    Eigen::VectorXd klToUniform(S);
    const double logA = std::log(static_cast<double>(A));
    for (Eigen::Index s = 0; s < S; ++s)
        klToUniform(s) = logA - entropyOfRow(in.targetLogPolicy, s);

    OptimalityGap out;
    learn::FixedPointStats stats;
    const Eigen::MatrixXd qReward = product.evaluatePolicy(in.labels, policy, Eigen::VectorXd(),
                                                           in.gamma, in.solver, &stats, stop);
    out.sweeps += stats.iterations;
    out.converged = stats.converged;
    learn::ArrivalLabels unpaid = in.labels;
    unpaid.reward.setZero();
    const Eigen::MatrixXd qRegulariser =
        product.evaluatePolicy(unpaid, policy, klToUniform, in.gamma, in.solver, &stats, stop);
    out.sweeps += stats.iterations;
    out.converged = out.converged && stats.converged;

    const GapFunction f(in, qReward, qRegulariser);
    const double beta = in.temperature > 0.0 ? 1.0 / in.temperature
                                             : fittedBeta(f, 1.0 / in.startTemperature, stop);
    out.temperature = 1.0 / beta;
    // Q / tau = Q_r / tau + Q_k: the improved policy on every state.
    Eigen::MatrixXd logits = beta * qReward + qRegulariser;
    Eigen::ArrayXd zMax = logits.col(0).array();
    for (Eigen::Index a = 1; a < A; ++a)
        zMax = zMax.max(logits.col(a).array());
    Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(S);
    for (Eigen::Index a = 0; a < A; ++a)
        sum += (logits.col(a).array() - zMax).exp();
    const Eigen::ArrayXd lse = zMax + sum.log();
    for (Eigen::Index a = 0; a < A; ++a)
        logits.col(a).array() -= lse;
    out.improvedLogPolicy = std::move(logits);
    for (size_t k = 0; k < in.states.size(); ++k)
        out.gap +=
            in.weights[k] * categoricalKl(in.targetLogPolicy, out.improvedLogPolicy, in.states[k]);
    return out;
}

} // namespace ltlens::search
