// `ltlens-cli bench-learners`: the environment's learner benchmark (ExactHooks::benchLearners):
// PPO throughput with its split between environment, forward passes and updates, and the cost
// of evaluating policy files. A benchmark, not a test: nothing here passes or fails.
#include "commands.h"
#include "run_common.h"
#include "search/exact_hooks.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <iostream>

namespace ltlens::cli {

Command addBenchLearnersCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        std::string spec;
        long long steps = 200000;
        bool paper = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "bench-learners",
        "Measure PPO steps per second (per phase) and policy-file evaluation time");
    addRunOptions(cmd, o->run);
    cmd->add_option("--spec", o->spec,
                    "formula PPO is trained for (default: the environment's benchmark formula)");
    cmd->add_option("--steps", o->steps, "environment steps of the PPO run")
        ->check(CLI::Range(1000LL, 100000000LL));
    cmd->add_flag("--paper", o->paper,
                  "the paper's PPO settings (25 envs, one batch of 50,000, 10 epochs)");
    return {cmd, [o]() {
                const Experiment ex = loadWithSettings(o->run);
                const search::ExactHooks* exact = ex.environment.exactHooks();
                if (!exact || !exact->benchLearners)
                    throw InputError(o->run.experiment +
                                     ": environment.type: " + ex.environment.name() +
                                     " has no learner benchmark (it needs an exact model)");
                search::LearnerBenchOptions options;
                options.spec = o->spec;
                options.steps = o->steps;
                options.paperSettings = o->paper;
                exact->benchLearners(ex, options, std::cout, stopToken());
                return 0;
            }};
}

} // namespace ltlens::cli
