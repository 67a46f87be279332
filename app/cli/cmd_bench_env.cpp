// `ltlens-cli bench-env`: environment steps per second on one thread, without learning, for the
// figures in docs/performance.md. A benchmark: nothing here passes or fails.
#include "commands.h"
#include "env/registry.h"
#include "logic/parser.h"
#include "run_common.h"
#include "search/rollout_evaluator.h"
#include "search/step_benchmark.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <cstdio>
#include <filesystem>
#include <random>

namespace ltlens::cli {

namespace {

automaton::RewardConfig denseReward()
{
    automaton::RewardConfig reward;
    reward.kind = automaton::RewardConfig::Kind::Dense;
    return reward;
}

// A built-in environment at its default settings, with one predicate per feature (threshold 1)
// and the formula F(first) & G(!second): the product's cost hardly depends on the formula.
Experiment builtinExperiment(const std::string& name)
{
    const env::RegisteredType* type = env::findBuiltin(name);
    if (!type)
        throw InputError("bench-env: '" + name +
                         "' is neither an environment built in nor an experiment file");
    Experiment ex;
    ex.name = name;
    ex.environment.type = name;
    ex.environment.builtin = type;
    try {
        ex.environment.simulator = type->type->create(nlohmann::json::object());
    } catch (const env::SettingsError& e) {
        throw InputError("bench-env: " + name + " has no default for a setting (" + e.what() +
                         "): give an experiment file");
    }
    ex.environment.maxSteps = ex.environment.simulator->maxSteps();
    std::vector<logic::Predicate> predicates;
    for (const auto& f : ex.environment.simulator->features())
        predicates.push_back({"p_" + f.name, f.name, 1.0, ""});
    ex.predicates = logic::PredicateSet(std::move(predicates));
    ex.reward = denseReward();
    return ex;
}

std::string benchFormula(const Experiment& ex, const std::string& given)
{
    if (!given.empty())
        return given;
    if (ex.target.spec)
        return *ex.target.spec;
    const auto names = ex.predicates.names();
    return "F(" + names.at(0) + ") & G(!" + names.at(1) + ")";
}

} // namespace

Command addBenchEnvCommand(CLI::App& app)
{
    struct Options {
        std::string env;
        std::string spec;
        long long steps = 1000000;
        std::uint64_t seed = 1;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "bench-env", "Environment steps per second on one thread, with random actions");
    cmd->add_option("env", o->env,
                    "an environment built in (" + env::builtinNames() +
                        ") at its default settings, or an experiment file (any environment, "
                        "plugins too)")
        ->required();
    cmd->add_option("--spec", o->spec,
                    "the formula of the product task (default: the experiment's target.spec)");
    cmd->add_option("--steps", o->steps, "policy steps to time")
        ->check(CLI::Range(1000LL, 1000000000LL));
    cmd->add_option("--seed", o->seed, "seed of the random actions and resets")
        ->check(seedRange()); // an unsigned option would take -5 as 2^64 - 5
    return {cmd, [o]() {
                const bool isFile = std::filesystem::path(o->env).extension() == ".json";
                const Experiment ex = isFile ? loadExperiment(o->env) : builtinExperiment(o->env);
                logic::Explanation spec;
                try {
                    spec = logic::parseExplanation(benchFormula(ex, o->spec), ex.predicates);
                } catch (const logic::ParseError& err) {
                    throw InputError(std::string("--spec: ") + err.what());
                }
                const auto& environment = *ex.environment.simulator;
                std::mt19937_64 rng(o->seed);
                const auto sim = search::timeSimulator(environment, o->steps, rng, stopToken());
                const auto task = search::productTaskOf(ex, spec);
                const auto product = search::timeProduct(task, o->steps, rng, stopToken());
                const auto actions = environment.actionSpace();
                std::printf("%s, 1 thread, random actions, %lld policy steps (%s %d, observation "
                            "%d, %zu features)\n",
                            ex.environment.name().c_str(), o->steps,
                            actions.discrete() ? "discrete" : "box", actions.size,
                            environment.observationSize(), environment.features().size());
                std::printf("  simulator:    %.0f steps/s (%.2f s, %lld episodes)\n",
                            sim.stepsPerSecond(), sim.seconds, sim.episodes);
                std::printf("  product task: %.0f steps/s (%.2f s, %lld episodes; automaton, "
                            "reward, observation)\n",
                            product.stepsPerSecond(), product.seconds, product.episodes);
                return 0;
            }};
}

} // namespace ltlens::cli
