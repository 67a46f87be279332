#pragma once

#include "gap_problem.h"
#include "learn/exact_product.h"
#include "learn/fixed_point.h"

#include <Eigen/Core>
#include <stop_token>
#include <vector>

namespace ltlens::search {

// How far a target is from soft-optimal under one candidate's product, with nothing trained
// (docs/method.md, "The optimality gap"):
//
//     gap = sum_k w_k KL( pi_t(.|s_k) || softmax(Q(s_k,.) / tau) )
//
// where Q is the target's own soft Q-function under the candidate's reward and termination, with
// the regulariser of soft value iteration (the KL to the uniform policy) at the same tau. A target
// that is soft-optimal for the candidate at tau is the fixed point of that improvement step, so
// its gap is 0.
//
// Q is linear in tau: Q = Q_r + tau Q_k, with Q_r the target's Q-function under the reward and
// Q_k that of its regulariser, each one policy evaluation. The improved policy's logits are then
// Q_r / tau + Q_k, and the gap as a function of 1/tau is a cross-entropy of a softmax affine in
// 1/tau plus a constant, hence convex: the maximum-likelihood temperature is unique and a
// safeguarded Newton iteration finds it.
struct OptimalityGapInputs {
    const learn::ExactProduct& product;
    const learn::ArrivalLabels& labels;
    const Eigen::MatrixXd& targetLogPolicy; // states x actions
    const std::vector<int>& states;         // the evaluation states
    const std::vector<double>& weights;     // their weights, summing to 1
    double gamma = 0.99;
    double temperature = 0.0;        // the improvement step's; 0: fitted by maximum likelihood
    double startTemperature = 0.003; // where the fit starts (the candidates' temperature)
    learn::FixedPointConfig solver;
};

struct OptimalityGap {
    double gap = 0.0;
    double temperature = 0.0;          // fitted or given
    Eigen::MatrixXd improvedLogPolicy; // softmax(Q / tau) on every state, log-probabilities
    int sweeps = 0;                    // applications of the two policy evaluations' operators
    bool converged = true;
};

// Throws ltlens::Cancelled when `stop` is requested.
OptimalityGap optimalityGap(const OptimalityGapInputs& in, std::stop_token stop = {});

} // namespace ltlens::search
