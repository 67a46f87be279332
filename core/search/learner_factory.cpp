#include "learner_factory.h"

#include "util/errors.h"

namespace ltlens::search {

learn::SoftViConfig softViConfig(const LearnerConfig& config)
{
    learn::SoftViConfig c;
    c.gamma = config.gamma;
    c.temperature = config.temperature;
    c.solver.tolerance = config.tolerance;
    c.solver.maxIterations = config.maxSweeps;
    c.solver.andersonMemory = config.andersonMemory;
    c.kernels = config.kernels;
    return c;
}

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

} // namespace ltlens::search
