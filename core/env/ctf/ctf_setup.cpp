#include "env/ctf/ctf_setup.h"

#include "env/ctf/ctf_training.h"
#include "logic/parser.h"
#include "search/memory_estimate.h"
#include "env/ctf/ctf_environment.h"
#include "env/ctf/ctf_policy.h"
#include "policy/policy_file.h"
#include "search/run_setup.h"
#include "util/errors.h"

#include <chrono>
#include <cmath>

namespace ltlens::search {

double ctfModelBytes(int freeCells, int predicates, int andersonMemory)
{
    constexpr double kDouble = 8.0;
    const double f = freeCells;
    const double states = 2.0 * f * f;
    // Per state: the model's 6 features; the product's robustness (one per predicate) and its
    // battle flags (F^2 bytes); the target's log-policy, entropy and visits (5 + 2 doubles).
    const double shared = kDouble * (6.0 + predicates + 7.0) + 0.5;
    // Per state, one candidate's solve: arrival labels (1 byte + reward), values, Q and log-pi
    // (5 each), the workspace (arrival value, two F^2 arrays, max and sum), Anderson's 2 m
    // history vectors and the episode statistics' distributions and visits (3).
    const double solve =
        1.0 + kDouble * (1.0 + 1.0 + 5.0 + 5.0 + 1.0 + 1.0 + 2.0 + 2.0 * andersonMemory + 3.0);
    return states * (shared + solve);
}

void requireCtfRunMemory(const Experiment& experiment, const env::ctf::Map& map)
{
    const int f = static_cast<int>(map.freeCells().size());
    std::string cells = std::to_string(f);
    for (int k = static_cast<int>(cells.size()) - 3; k > 0; k -= 3)
        cells.insert(static_cast<size_t>(k), ",");
    const MemoryPart model{map.fileName(),
                           "the capture-the-flag model of this map (" + cells + " free cells)",
                           ctfModelBytes(f, static_cast<int>(experiment.predicates.size()),
                                         experiment.learner.andersonMemory)};
    // PPO's "cells" input features: the one-hot cells of blue and red, and six more.
    const auto inputs = [&map](const LearnerConfig& l) {
        return l.ppo.features == "cells" ? 2 * map.rows() * map.cols() + 6
                                         : env::ctf::kObservationSize;
    };
    requireRunMemory(experiment, {model}, inputs);
}

std::shared_ptr<const env::ctf::CtfModel> loadCtfModel(const Experiment& experiment,
                                                       std::stop_token stop)
{
    const auto& environment = env::ctf::ctfEnvironment(experiment.environment);
    env::ctf::Map map = env::ctf::Map::load(environment.mapFile());
    requireCtfRunMemory(experiment, map);
    if (stop.stop_requested())
        throw Cancelled();
    auto model =
        std::make_shared<const env::ctf::CtfModel>(std::move(map), environment.rules(), stop);
    if (stop.stop_requested())
        throw Cancelled();
    return model;
}

CtfSetup prepareCtf(const Experiment& experiment,
                    const std::optional<std::filesystem::path>& policyOverride,
                    std::stop_token stop)
{
    const auto start = std::chrono::steady_clock::now();
    CtfSetup setup;
    auto model = loadCtfModel(experiment, stop);
    auto product = std::make_shared<learn::CtfProduct>(*model, experiment.predicates, stop);
    if (stop.stop_requested())
        throw Cancelled();
    const std::string file = experiment.file.empty() ? "<experiment>" : experiment.file.string();

    Eigen::MatrixXd target;
    const auto policyFile = policyOverride ? policyOverride : experiment.target.policy;
    if (policyFile) {
        const auto policy = policy::TorchScriptPolicy::load(*policyFile);
        target = policy::ctfLogPolicy(policy, *model);
        setup.targetDescription = "policy " + policyFile->string();
        if (policy.info().spec)
            setup.targetSpec =
                parseTargetSpec(*policy.info().spec, experiment, policyFile->string() + ": spec");
    } else if (experiment.target.spec) {
        setup.targetSpec =
            parseTargetSpec(*experiment.target.spec, experiment, file + ": target.spec");
        const LearnerConfig learner = experiment.target.learner.value_or(experiment.learner);
        if (learner.type == "soft-vi") {
            target = trainTabularPolicy(*product, *setup.targetSpec, learner, experiment.reward,
                                        nullptr, stop);
            setup.targetDescription = "trained for " + *experiment.target.spec +
                                      " (soft-vi, temperature " +
                                      std::to_string(learner.temperature) + ")";
        } else {
            target = trainCtfPolicy(product, *setup.targetSpec, learner, experiment.reward,
                                    learner.seed, stop)
                         .logPolicy;
            setup.targetDescription = "trained for " + *experiment.target.spec + " (" +
                                      learner.type + ", seed " + std::to_string(learner.seed) + ")";
        }
    } else {
        throw noTargetError(experiment);
    }
    setup.uniformTarget = isUniformPolicy(target);
    setup.evaluator =
        std::make_shared<ExactEvaluator>(experiment, product, std::move(target), setup.targetSpec,
                                         ctfRlTrainer(product));
    setup.model = std::move(model);
    setup.product = std::move(product);
    setup.setupSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return setup;
}

} // namespace ltlens::search
