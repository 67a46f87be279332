#pragma once

#include <Eigen/Core>
#include <stop_token>

namespace ltlens::search {

// One soft improvement step of a target, on a set of states, in the form every estimate of the
// optimality gap reduces to (docs/method.md, "The optimality gap"). Per state i the improved
// policy is a softmax over atoms k (the actions of a discrete task, sampled actions of a box
// task) with logits beta * qReward(i,k) + offset(i,k), beta = 1 / tau; offset holds the
// regulariser's Q-values and, for sampled atoms, the log of their base-measure weight. The
// state's KL from the target to the improved policy is then
//
//     constant(i) - beta * targetMeanReward(i) - targetMeanOffset(i) + lse_k(beta r + offset)
//
// with the target's expectations of Q_r and of the offset's Q-values. It is convex in beta, so
// the maximum-likelihood temperature is unique.
struct GapProblem {
    Eigen::ArrayXXd qReward; // states x atoms
    Eigen::ArrayXXd offset;  // states x atoms
    Eigen::ArrayXd targetMeanReward;
    Eigen::ArrayXd targetMeanOffset;
    Eigen::ArrayXd constant;
    Eigen::ArrayXd weight; // sums to 1
};

// The gap's minimiser over beta in [1 / kMaxGapTemperature, 1 / kMinGapTemperature], from
// `startBeta`. Throws ltlens::Cancelled when `stop` is requested.
double fittedGapBeta(const GapProblem& problem, double startBeta, std::stop_token stop = {});
// Per state, KL(target || improved) at beta.
Eigen::ArrayXd gapTerms(const GapProblem& problem, double beta);
// Per state and atom, the improved policy's log-probabilities at beta.
Eigen::ArrayXXd improvedLogWeights(const GapProblem& problem, double beta);

// The temperatures the fit may return: beyond these the improved policy is uniform or greedy to
// within double precision on a reward scale of 1.
inline constexpr double kMinGapTemperature = 1e-6;
inline constexpr double kMaxGapTemperature = 1e4;

} // namespace ltlens::search
