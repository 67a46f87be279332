#include "search/train_target.h"

#include "exec/seeding.h"
#include "logic/printers.h"
#include "search/exact_hooks.h"
#include "search/memory_estimate.h"
#include "search/rollout_evaluator.h"
#include "search/sampled_evaluator.h"
#include "util/atomic_file.h"
#include "util/errors.h"

#include <limits>
#include <memory>
#include <sstream>

namespace ltlens::search {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TrainedTarget trainOnSimulator(const Experiment& ex, const std::optional<logic::Explanation>& spec,
                               const learn::ProgressCallback& progress, std::stop_token stop)
{
    const std::string own = ex.environment.simulator->rewardName();
    if (!spec && own.empty())
        throw InputError(ex.environment.name() + " has no reward of its own: give a spec");
    requireRunMemory(ex);
    const auto task = productTaskOf(ex, spec,
                                    spec ? learn::ProductTask::Reward::Automaton
                                         : learn::ProductTask::Reward::Environment);
    auto trained = trainRlPolicy(task, ex.learner, ex.learner.seed, stop, progress);
    const auto episodes = rollEpisodes(*trained.network, task, ex.evaluation.episodes,
                                       exec::deriveSeed(ex.learner.seed, "report"), stop);
    TrainedTarget out;
    out.stats = trained.stats;
    out.rl = true;
    out.episodes = ex.evaluation.episodes;
    out.expectedReturn = episodes.meanReturn;
    out.goalProbability = spec ? episodes.goalProbability : kNan;
    out.trapProbability = spec ? episodes.trapProbability : kNan;
    out.meanLength = episodes.meanLength;
    out.crashProbability = episodes.crashProbability;
    out.arrivalProbability = episodes.arrivalProbability;
    std::shared_ptr<const policy::TorchScriptPolicy> network = std::move(trained.network);
    std::optional<std::string> attribute;
    if (spec) {
        out.trainedFor = logic::canonicalString(*spec, ex.predicates.names());
        attribute = out.trainedFor;
    } else {
        out.trainedFor = "the " + own + " reward";
    }
    out.save = [network, attribute](const std::filesystem::path& path,
                                    policy::TorchScriptPolicy::Format format) {
        if (attribute)
            network->save(path, *attribute, format);
        else
            network->save(path, format);
    };
    return out;
}

} // namespace

TrainedTarget trainTarget(const Experiment& ex, const std::optional<logic::Explanation>& spec,
                          const learn::ProgressCallback& progress, std::stop_token stop)
{
    if (!ex.environment.exact())
        return trainOnSimulator(ex, spec, progress, stop);
    const std::string where = ex.file.empty() ? ex.name : ex.file.string();
    if (!spec)
        throw InputError(where + ": environment.type: " + ex.environment.name() +
                         " is trained for a spec only");
    const ExactHooks& exact = *ex.environment.exactHooks();
    if (!exact.trainTarget)
        throw InputError(where + ": environment.type: " + ex.environment.name() +
                         "'s finite model writes no policy files yet; give the experiment a "
                         "target.spec instead");
    const std::string canonical = logic::canonicalString(*spec, ex.predicates.names());
    ExactTarget trained = exact.trainTarget(ex, *spec, canonical, progress, stop);
    TrainedTarget out;
    out.stats = trained.stats;
    out.trainedFor = canonical;
    out.rl = trained.rl;
    out.exact = true;
    out.expectedReturn = trained.expectedReturn;
    out.goalProbability = trained.goalProbability;
    out.trapProbability = trained.trapProbability;
    out.meanLength = trained.meanLength;
    out.crashProbability = kNan;
    out.arrivalProbability = kNan;
    out.save = std::move(trained.save);
    return out;
}

void saveTargetAtomically(const TrainedTarget& target, const std::filesystem::path& file,
                          policy::TorchScriptPolicy::Format format)
{
    AtomicFiles files;
    const std::string temporary = files.temporaryFor(file).string();
    try {
        target.save(temporary, format);
    } catch (const InputError& e) {
        std::string message = e.what();
        if (message.rfind(temporary, 0) == 0)
            message = file.string() + message.substr(temporary.size());
        throw InputError(message);
    }
    files.stageWritten(file);
    files.commit();
}

std::string trainingCurveCsv(const learn::TrainStats& stats)
{
    std::ostringstream out;
    out << "steps,episodes,mean_return,mean_length,policy_loss,value_loss,entropy,extra\n";
    for (const auto& p : stats.curve)
        out << p.steps << ',' << p.episodes << ',' << p.meanEpisodeReturn << ','
            << p.meanEpisodeLength << ',' << p.policyLoss << ',' << p.valueLoss << ',' << p.entropy
            << ',' << p.extra << '\n';
    return out.str();
}

} // namespace ltlens::search
