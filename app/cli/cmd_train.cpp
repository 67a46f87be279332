#include "commands.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "policy/policy_file.h"
#include "run_common.h"
#include "util/errors.h"

#include <chrono>
#include <iostream>

namespace ltlens::cli {

Command addTrainTargetCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        std::string spec;
        std::string out;
        std::string learner = "soft-vi";
        long long seed = 0;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("train-target", "Train a target policy for a spec and write it as a policy file");
    addRunOptions(cmd, o->run);
    cmd->add_option("--spec", o->spec, "the formula the target optimises")->required();
    cmd->add_option("--out", o->out, "policy file to write (.pt)")->required();
    cmd->add_option("--learner", o->learner, "learner (soft-vi)");
    cmd->add_option("--seed", o->seed, "seed (soft-vi is exact and ignores it)")->check(CLI::NonNegativeNumber);
    return {cmd, [o]() {
        if (o->learner != "soft-vi")
            throw InputError("--learner: unknown learner '" + o->learner + "' (known: soft-vi)");
        const Experiment ex = loadWithSettings(o->run);
        logic::Explanation spec;
        try {
            spec = logic::parseExplanation(o->spec, ex.predicates);
        } catch (const logic::ParseError& err) {
            throw InputError(std::string("--spec: ") + err.what());
        }
        if (!spec.isValid())
            throw InputError("--spec: each part needs at least one predicate");
        const auto start = std::chrono::steady_clock::now();
        const env::ctf::CtfModel model(env::ctf::Map::load(ex.environment.map), search::ctfRules(ex.environment));
        const learn::CtfProduct product(model, ex.predicates);
        learn::FixedPointStats stats;
        const auto logPolicy = search::trainTabularPolicy(product, spec, ex.learner, ex.reward, &stats);
        const auto labels = product.label(spec, ex.reward);
        const auto episode = product.episodeStats(labels, logPolicy);
        const std::string canonical = logic::canonicalString(spec, ex.predicates.names());
        policy::saveCtfTablePolicy(o->out, model, logPolicy, canonical);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cout << "trained " << canonical << " with soft-vi (gamma " << ex.learner.gamma << ", temperature "
                  << ex.learner.temperature << "): " << stats.iterations << " sweeps, residual " << stats.residual
                  << "\nexpected return " << episode.expectedReturn << ", P(goal) " << episode.goalProbability
                  << ", P(trap) " << episode.trapProbability << ", mean length " << episode.meanLength << "\nwrote "
                  << o->out << " in " << seconds << " s\n";
        return 0;
    }};
}

} // namespace ltlens::cli
