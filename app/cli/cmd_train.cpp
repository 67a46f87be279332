#include "commands.h"
#include "logic/parser.h"
#include "policy/policy_file.h"
#include "run_common.h"
#include "search/train_target.h"
#include "stop_signals.h"
#include "util/atomic_file.h"
#include "util/errors.h"

#include <chrono>
#include <cmath>
#include <iostream>

namespace ltlens::cli {

namespace {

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

void printTrained(const Experiment& ex, const search::TrainedTarget& t, const std::string& out,
                  double seconds)
{
    const auto& st = t.stats;
    std::cout << "trained " << t.trainedFor << " with " << ex.learner.type;
    if (t.rl)
        std::cout << " (seed " << ex.learner.seed << "): " << st.envSteps << " environment steps, "
                  << st.updates << " updates in " << st.seconds << " s";
    if (t.rl && t.exact)
        std::cout << " (" << static_cast<long long>(st.envSteps / std::max(st.seconds, 1e-9))
                  << " steps/s; environment " << st.envSeconds << " s, forward "
                  << st.forwardSeconds << " s, update " << st.updateSeconds << " s)";
    if (!t.rl)
        std::cout << " (gamma " << ex.learner.gamma << ", temperature " << ex.learner.temperature
                  << "): " << st.updates << " sweeps, residual "
                  << (st.curve.empty() ? 0.0 : st.curve.back().valueLoss);
    if (t.exact) {
        std::cout << "\nexpected return " << t.expectedReturn << ", P(goal) " << t.goalProbability
                  << ", P(trap) " << t.trapProbability;
    } else {
        std::cout << "\n"
                  << t.episodes << " episodes with the mean action: mean return "
                  << t.expectedReturn;
        // Goal and trap are the automaton's: a target trained for a reward has none.
        if (!std::isnan(t.goalProbability))
            std::cout << ", P(goal) " << t.goalProbability << ", P(trap) " << t.trapProbability;
        std::cout << " (environment ends: failures " << t.crashProbability << ", own goal reached "
                  << t.arrivalProbability << ")";
    }
    std::cout << ", mean length " << t.meanLength << "\nwrote " << out << " in " << seconds
              << " s\n";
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
            std::optional<logic::Explanation> spec;
            if (!o->reward.empty()) {
                const std::string own =
                    ex.environment.exact() ? std::string() : ex.environment.simulator->rewardName();
                if (own != o->reward)
                    throw InputError("--reward " + o->reward + ": " + ex.environment.name() +
                                     (own.empty() ? " has no reward of its own"
                                                  : "'s own reward is '" + own + "'"));
            } else {
                if (o->spec.empty())
                    throw InputError(
                        "give --spec (or --reward NAME for an environment's own reward)");
                try {
                    spec = logic::parseExplanation(o->spec, ex.predicates);
                } catch (const logic::ParseError& err) {
                    throw InputError(std::string("--spec: ") + err.what());
                }
                if (!spec->isValid())
                    throw InputError("--spec: each part needs at least one predicate");
            }
            // Soft value iteration's sweeps take a moment; only RL trainings print progress.
            const bool sweeps = ex.environment.exact() && ex.learner.type == "soft-vi";
            const auto trained =
                search::trainTarget(ex, spec, printProgress(o->run.quiet || sweeps), stopToken());
            search::saveTargetAtomically(trained, o->out, format);
            if (!o->curve.empty())
                writeFileAtomically(o->curve, search::trainingCurveCsv(trained.stats));
            printTrained(
                ex, trained, o->out,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
            return 0;
        }};
}

} // namespace ltlens::cli
