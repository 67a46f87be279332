#pragma once

// A first look before any training: every class of the space ranked by how much more often the
// target's episodes satisfy its formula than a uniform random policy's (behavioural fidelity,
// docs/method.md). Exact on enumerated models: the state distribution is propagated, nothing is
// solved or trained. On simulators, Monte Carlo: every class is judged on the rollout
// evaluator's recorded episodes (the target's and a random policy's).

#include "automaton/reward.h"
#include "exact_evaluator.h"
#include "logic/space.h"
#include "rollout_evaluator.h"

#include <string>
#include <vector>

namespace ltlens::exec {
class WorkerPool;
}

namespace ltlens::search {

struct ScreenRow {
    logic::CanonicalKey key;
    std::string spec;
    int literals = 0;
    double targetSatisfaction = 0.0;  // P(the target's episodes satisfy the formula)
    double uniformSatisfaction = 0.0; // the same with every action equally likely
    double lift() const { return targetSatisfaction - uniformSatisfaction; }
};

// Every class of `space`, by lift (then target satisfaction, fewer literals, canonical string).
// The result does not depend on the pool's thread count.
std::vector<ScreenRow> screenExact(const ExactEvaluator& evaluator,
                                   const logic::ExplanationSpace& space,
                                   const std::vector<std::string>& predicateNames,
                                   const automaton::RewardConfig& reward, exec::WorkerPool& pool);

// The same from the recorded episodes of a simulator's rollout evaluator; InputError when it
// recorded none (evaluation.fidelity = false).
std::vector<ScreenRow> screenSampled(const RolloutEvaluator& evaluator,
                                     const Experiment& experiment,
                                     const logic::ExplanationSpace& space, exec::WorkerPool& pool);

struct Screening {
    std::vector<ScreenRow> rows;
    std::string how; // "exact" or "Monte Carlo, N episodes each"
};

// Whichever of the two the run's evaluator allows: exact on an enumerated model, else Monte
// Carlo on its recorded episodes.
Screening screen(const Evaluator& evaluator, const Experiment& experiment,
                 const logic::ExplanationSpace& space, exec::WorkerPool& pool);

} // namespace ltlens::search
