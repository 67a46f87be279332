#include "sampled_evaluator.h"

#include "automaton/fspa.h"
#include "learner_factory.h"
#include "learn/rl/rl_task.h"
#include "util/errors.h"

#include <cmath>
#include <numbers>

namespace ltlens::search {

EpisodeEnd episodeEnd(int automatonState, bool envEnded)
{
    if (automatonState == automaton::Fspa::kGoal)
        return EpisodeEnd::Goal;
    if (automatonState == automaton::Fspa::kTrap || envEnded)
        return EpisodeEnd::Trap;
    return EpisodeEnd::TimeLimit;
}

learn::TrainedPolicy trainRlPolicy(const learn::RlTask& task, const LearnerConfig& learner,
                                   std::uint64_t seed, std::stop_token stop,
                                   const learn::ProgressCallback& progress)
{
    if (learner.type == "soft-vi")
        throw InputError("learner.type: soft-vi needs an enumerable environment; " +
                         task.envName() + " has no enumerable model (use ppo or sac)");
    return makeLearner(learner)->train(task, seed, stop, progress);
}

double gaussianEntropy(double logStd)
{
    return 0.5 * (1.0 + std::log(2.0 * std::numbers::pi)) + logStd;
}

} // namespace ltlens::search
