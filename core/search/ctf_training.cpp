#include "ctf_training.h"

#include "ctf_evaluator.h"
#include "learn/rl/ctf_task.h"
#include "policy/policy_file.h"
#include "util/errors.h"

namespace ltlens::search {

std::unique_ptr<learn::Learner> makeLearner(const LearnerConfig& config)
{
    if (config.type == "soft-vi")
        return learn::makeSoftViLearner(softViConfig(config));
    if (config.type == "ppo")
        return learn::makePpoLearner(config.ppo, config.gamma);
    if (config.type == "sac")
        return learn::makeSacLearner(config.sac, config.gamma);
    throw InputError("learner.type: unknown learner '" + config.type +
                     "' (known: soft-vi, ppo, sac)");
}

CtfTrained trainCtfPolicy(std::shared_ptr<const learn::CtfProduct> product,
                          const logic::Explanation& spec, const LearnerConfig& learner,
                          const automaton::RewardConfig& reward, std::uint64_t seed,
                          std::stop_token stop, const learn::ProgressCallback& progress)
{
    CtfTrained out;
    out.labels = product->label(spec, reward);
    const learn::CtfTask task(product, out.labels);
    out.trained = makeLearner(learner)->train(task, seed, stop, progress);
    if (out.trained.network)
        out.logPolicy = policy::ctfLogPolicy(*out.trained.network, product->model());
    else
        out.logPolicy = out.trained.table;
    return out;
}

} // namespace ltlens::search
