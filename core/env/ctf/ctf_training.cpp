#include "env/ctf/ctf_training.h"

#include "search/exact_evaluator.h"
#include "env/ctf/ctf_task.h"
#include "env/ctf/ctf_policy.h"
#include "search/learner_factory.h"
#include "util/errors.h"

namespace ltlens::search {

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
        out.logPolicy = ctfLogPolicy(*out.trained.network, product->model());
    else
        out.logPolicy = out.trained.table;
    return out;
}

ExactRlTrainer ctfRlTrainer(std::shared_ptr<const learn::CtfProduct> product)
{
    return [product](const logic::Explanation& spec, const LearnerConfig& learner,
                     const automaton::RewardConfig& reward, std::uint64_t seed,
                     std::stop_token stop) {
        auto trained = trainCtfPolicy(product, spec, learner, reward, seed, stop);
        return ExactTrained{std::move(trained.logPolicy), std::move(trained.trained.stats)};
    };
}

} // namespace ltlens::search
