#pragma once

#include "experiment/experiment.h"
#include "env/ctf/ctf_product.h"
#include "search/exact_evaluator.h"
#include "search/learner_factory.h"
#include "learn/rl/learner.h"

#include <Eigen/Core>
#include <memory>
#include <stop_token>

namespace ltlens::search {

struct CtfTrained {
    Eigen::MatrixXd logPolicy;    // log pi(a|s) for every environment state (states x 5)
    learn::TrainedPolicy trained; // the network (RL learners) and the training statistics
    learn::ArrivalLabels labels;
};

// Trains a capture-the-flag policy for `spec` with the configured learner. RL policies are then
// evaluated on every state, so the exact statistics apply to them too. Throws Cancelled.
CtfTrained trainCtfPolicy(std::shared_ptr<const learn::CtfProduct> product,
                          const logic::Explanation& spec, const LearnerConfig& learner,
                          const automaton::RewardConfig& reward, std::uint64_t seed,
                          std::stop_token stop = {}, const learn::ProgressCallback& progress = {});

// RL candidates of the exact evaluator on this product (trainCtfPolicy).
ExactRlTrainer ctfRlTrainer(std::shared_ptr<const learn::CtfProduct> product);

} // namespace ltlens::search
