#include "commands.h"
#include "exec/seeding.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "policy/policy_file.h"
#include "run_common.h"
#include "search/exact_hooks.h"
#include "search/memory_estimate.h"
#include "search/rollout_evaluator.h"
#include "stop_signals.h"
#include "util/atomic_file.h"
#include "util/errors.h"

#include <chrono>
#include <functional>
#include <iostream>
#include <sstream>

namespace ltlens::cli {

namespace {

void writeCurve(const std::string& file, const learn::TrainStats& stats)
{
    std::ostringstream out;
    out << "steps,episodes,mean_return,mean_length,policy_loss,value_loss,entropy,extra\n";
    for (const auto& p : stats.curve)
        out << p.steps << ',' << p.episodes << ',' << p.meanEpisodeReturn << ','
            << p.meanEpisodeLength << ',' << p.policyLoss << ',' << p.valueLoss << ',' << p.entropy
            << ',' << p.extra << '\n';
    writeFileAtomically(file, out.str());
}

// Saves the policy under a temporary name and renames it over `file` once it is complete, so a
// failed save never leaves a truncated policy file; errors name `file`, not the temporary.
void savePolicyAtomically(const std::string& file,
                          const std::function<void(const std::string&)>& save)
{
    AtomicFiles files;
    const std::string temporary = files.temporaryFor(file).string();
    try {
        save(temporary);
    } catch (const InputError& e) {
        std::string message = e.what();
        if (message.rfind(temporary, 0) == 0)
            message = file + message.substr(temporary.size());
        throw InputError(message);
    }
    files.stageWritten(file);
    files.commit();
}

learn::ProgressCallback printProgress(bool quiet)
{
    if (quiet)
        return {};
    return [](const learn::TrainProgress& p) {
        std::cout << "  step " << p.steps << "/" << p.totalSteps << "  episodes " << p.episodes
                  << "  mean return " << p.meanEpisodeReturn << "  length " << p.meanEpisodeLength
                  << "  entropy " << p.entropy << std::endl;
    };
}

// A simulator environment's target: trained on `task` (a spec's product, or the environment's
// own reward), saved with `spec` as its attribute when it has one, and reported with Monte-Carlo
// episodes of its mean action.
int trainSampledTarget(
    const Experiment& ex, const learn::ProductTask& task, const std::optional<std::string>& spec,
    const std::string& out, policy::TorchScriptPolicy::Format format, const std::string& curve,
    bool quiet, std::chrono::steady_clock::time_point start)
{
    search::requireRunMemory(ex);
    const auto trained =
        search::trainRlPolicy(task, ex.learner, ex.learner.seed, stopToken(), printProgress(quiet));
    savePolicyAtomically(out, [&](const std::string& path) {
        if (spec)
            trained.network->save(path, *spec, format);
        else
            trained.network->save(path, format);
    });
    if (!curve.empty())
        writeCurve(curve, trained.stats);
    const auto episodes = search::rollEpisodes(*trained.network, task, ex.evaluation.episodes,
                                               exec::deriveSeed(ex.learner.seed, "report"));
    const auto& st = trained.stats;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "trained "
              << spec.value_or("the " + ex.environment.simulator->rewardName() + " reward")
              << " with "
              << ex.learner.type << " (seed " << ex.learner.seed << "): " << st.envSteps
              << " environment steps, " << st.updates << " updates in " << st.seconds << " s\n"
              << ex.evaluation.episodes << " episodes with the mean action: mean return "
              << episodes.meanReturn;
    // Goal and trap are the automaton's: a target trained for a reward has none.
    if (spec)
        std::cout << ", P(goal) " << episodes.goalProbability << ", P(trap) "
                  << episodes.trapProbability;
    std::cout << " (environment ends: failures " << episodes.crashProbability
              << ", own goal reached " << episodes.arrivalProbability << ")";
    std::cout << ", mean length " << episodes.meanLength << "\nwrote " << out << " in " << seconds
              << " s\n";
    return 0;
}

} // namespace

Command addTrainTargetCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        std::string spec;
        std::string reward;
        std::string out;
        std::string learner;
        std::string curve;
        std::string format = "weights";
        long long seed = -1;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "train-target", "Train a target policy for a spec and write it as a policy file");
    addRunOptions(cmd, o->run);
    auto* specOption = cmd->add_option("--spec", o->spec, "the formula the target optimises");
    cmd->add_option("--reward", o->reward,
                    "train for the environment's own reward instead of a spec (its name, e.g. "
                    "goal-progress)")
        ->excludes(specOption);
    cmd->add_option("--out", o->out, "policy file to write (.ltp: weights-only)")->required();
    cmd->add_option("--format", o->format,
                    "weights (the default: no code, safe to share) or torchscript (a file "
                    "Python's torch.jit.load reads)")
        ->check(CLI::IsMember({"weights", "torchscript"}));
    cmd->add_option("--learner", o->learner,
                    "learner: soft-vi (exact), ppo or sac (default: the experiment's)");
    cmd->add_option("--seed", o->seed,
                    "seed of RL learners (default: learner.seed; soft-vi is exact)")
        ->check(seedRange());
    cmd->add_option("--curve", o->curve, "write the learning curve as CSV");
    return {
        cmd, [o]() {
            if (!o->learner.empty())
                o->run.settings.push_back("learner.type=\"" + o->learner + "\"");
            if (o->seed >= 0)
                o->run.settings.push_back("learner.seed=" + std::to_string(o->seed));
            const Experiment ex = loadWithSettings(o->run);
            // Before the training, not after it.
            requireWritable(o->out, "--out");
            if (!o->curve.empty())
                requireWritable(o->curve, "--curve");
            const auto start = std::chrono::steady_clock::now();
            const auto format = o->format == "torchscript"
                                    ? policy::TorchScriptPolicy::Format::TorchScript
                                    : policy::TorchScriptPolicy::Format::WeightsOnly;
            if (!o->reward.empty()) {
                const std::string own = ex.environment.simulator->rewardName();
                if (own != o->reward)
                    throw InputError("--reward " + o->reward + ": " + ex.environment.name() +
                                     (own.empty() ? " has no reward of its own"
                                                  : "'s own reward is '" + own + "'"));
                const auto task = search::productTaskOf(ex, std::nullopt,
                                                        learn::ProductTask::Reward::Environment);
                return trainSampledTarget(ex, task, std::nullopt, o->out, format, o->curve,
                                          o->run.quiet, start);
            }
            if (o->spec.empty())
                throw InputError("give --spec (or --reward NAME for an environment's own reward)");
            logic::Explanation spec;
            try {
                spec = logic::parseExplanation(o->spec, ex.predicates);
            } catch (const logic::ParseError& err) {
                throw InputError(std::string("--spec: ") + err.what());
            }
            if (!spec.isValid())
                throw InputError("--spec: each part needs at least one predicate");
            const std::string canonical = logic::canonicalString(spec, ex.predicates.names());
            if (!ex.environment.exact())
                return trainSampledTarget(ex, search::productTaskOf(ex, spec), canonical, o->out,
                                          format, o->curve, o->run.quiet, start);
            const search::ExactHooks& exact = *ex.environment.exactHooks();
            if (!exact.trainTarget)
                throw InputError(o->run.experiment + ": environment.type: " +
                                 ex.environment.name() +
                                 "'s finite model writes no policy files yet; give the experiment "
                                 "a target.spec instead");
            const bool rl = ex.learner.type != "soft-vi";
            learn::ProgressCallback progress;
            if (rl && !o->run.quiet)
                progress = [](const learn::TrainProgress& p) {
                    std::cout << "  step " << p.steps << "/" << p.totalSteps << "  episodes "
                              << p.episodes << "  mean return " << p.meanEpisodeReturn
                              << "  length " << p.meanEpisodeLength << "  entropy " << p.entropy
                              << std::endl;
                };
            const auto trained = exact.trainTarget(ex, spec, canonical, progress, stopToken());
            savePolicyAtomically(
                o->out, [&](const std::string& path) { trained.save(path, format); });
            if (!o->curve.empty())
                writeCurve(o->curve, trained.stats);
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            const auto& st = trained.stats;
            std::cout << "trained " << canonical << " with " << ex.learner.type;
            if (trained.rl)
                std::cout << " (seed " << ex.learner.seed << "): " << st.envSteps
                          << " environment steps, " << st.updates << " updates in " << st.seconds
                          << " s ("
                          << static_cast<long long>(st.envSteps / std::max(st.seconds, 1e-9))
                          << " steps/s; environment " << st.envSeconds << " s, forward "
                          << st.forwardSeconds << " s, update " << st.updateSeconds << " s)";
            else
                std::cout << " (gamma " << ex.learner.gamma << ", temperature "
                          << ex.learner.temperature << "): " << st.updates << " sweeps, residual "
                          << (st.curve.empty() ? 0.0 : st.curve.back().valueLoss);
            std::cout << "\nexpected return " << trained.expectedReturn << ", P(goal) "
                      << trained.goalProbability << ", P(trap) " << trained.trapProbability
                      << ", mean length " << trained.meanLength << "\nwrote " << o->out << " in "
                      << seconds << " s\n";
            return 0;
        }};
}

} // namespace ltlens::cli
