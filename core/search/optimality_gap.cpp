#include "optimality_gap.h"

#include "categorical.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ltlens::search {
namespace {

// The improvement step on the evaluation states: the atoms are the actions, the offset the
// regulariser's Q-values (the uniform base measure cancels in the softmax).
GapProblem gapProblemOf(const OptimalityGapInputs& in, const Eigen::MatrixXd& qReward,
                        const Eigen::MatrixXd& qRegulariser)
{
    const auto n = static_cast<Eigen::Index>(in.states.size());
    const Eigen::Index A = qReward.cols();
    GapProblem p;
    p.qReward.resize(n, A);
    p.offset.resize(n, A);
    p.targetMeanReward.setZero(n);
    p.targetMeanOffset.setZero(n);
    p.constant.resize(n);
    p.weight.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const int s = in.states[static_cast<size_t>(i)];
        p.weight(i) = in.weights[static_cast<size_t>(i)];
        p.constant(i) = -entropyOfRow(in.targetLogPolicy, s);
        for (Eigen::Index a = 0; a < A; ++a) {
            const double prob = std::exp(std::max(in.targetLogPolicy(s, a), kLogFloor));
            p.qReward(i, a) = qReward(s, a);
            p.offset(i, a) = qRegulariser(s, a);
            p.targetMeanReward(i) += prob * qReward(s, a);
            p.targetMeanOffset(i) += prob * qRegulariser(s, a);
        }
    }
    return p;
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

    const double beta = in.temperature > 0.0
                            ? 1.0 / in.temperature
                            : fittedGapBeta(gapProblemOf(in, qReward, qRegulariser),
                                            1.0 / in.startTemperature, stop);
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
