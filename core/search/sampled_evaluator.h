#pragma once

#include <ltlens/scene.h>
#include "evaluation.h"
#include "experiment/experiment.h"
#include "learn/rl/learner.h"
#include "policy/policy_file.h"
#include "state_views.h"

#include <span>
#include <stop_token>
#include <string>
#include <vector>

namespace ltlens::learn {
class RlTask;
}

namespace ltlens::search {

// An evaluator whose states are sampled from rollouts of the target (simulator environments);
// its views show the sampled states.
class SampledEvaluator : public Evaluator, public StateViews {
public:
    virtual int sampleSize() const = 0;
    // Box actions: the target's Gaussians on the sample (empty for discrete actions).
    virtual const policy::GaussianBatch& targetGaussian() const = 0;
};

// How an episode ended: the goal (a step that reaches it and also crashes still satisfies the
// formula), the trap or the environment's own end (a crash, a hazard) without the goal, or the
// time limit.
enum class EpisodeEnd { Goal, Trap, TimeLimit };
EpisodeEnd episodeEnd(int automatonState, bool envEnded);

// Monte-Carlo statistics of a policy on its product task, with its mean action.
struct RolloutEpisodes {
    double meanReturn = 0.0;
    double goalProbability = 0.0;
    double trapProbability = 0.0;    // the automaton's trap, or the environment ended it first
    double crashProbability = 0.0;   // episodes whose last step was a failure (StepResult)
    double arrivalProbability = 0.0; // episodes whose last step reached the environment's goal
    double meanLength = 0.0;
};

// Trains a policy for `task` with an RL learner (ppo or sac); InputError for soft-vi, which
// needs an enumerable environment.
learn::TrainedPolicy trainRlPolicy(const learn::RlTask& task, const LearnerConfig& learner,
                                   std::uint64_t seed, std::stop_token stop = {},
                                   const learn::ProgressCallback& progress = {});

// Differential entropy of a Gaussian with this log-std: (1 + ln(2 pi sigma^2)) / 2.
double gaussianEntropy(double logStd);

} // namespace ltlens::search
