#include "learner.h"

#include "util/errors.h"

namespace ltlens::learn {

TrainedPolicy Learner::train(const RlTask& task, std::uint64_t seed, std::stop_token stop,
                             const ProgressCallback& progress) const
{
    auto session = start(task, seed, stop);
    session->trainTo(configuredSteps(), stop, progress);
    return session->policy();
}

std::unique_ptr<TrainingSession> Learner::start(const RlTask&, std::uint64_t, std::stop_token) const
{
    throw InputError("learner " + name() + " solves in one piece; racing needs a learner whose "
                                           "training can be continued (ppo or sac)");
}

} // namespace ltlens::learn
