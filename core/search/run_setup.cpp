#include "run_setup.h"

#include "env/registry.h"
#include "exact_hooks.h"
#include "logic/parser.h"
#include "memory_estimate.h"
#include "policy/policy_file.h"
#include "rollout_evaluator.h"
#include "util/errors.h"

#include <chrono>

namespace ltlens::search {

namespace {

// A simulator environment's setup: the target (a policy file, or trained for target.spec by the
// RL learner) and the rollout evaluator on its sampled states.
RunSetup prepareSampled(const Experiment& experiment,
                        const std::optional<std::filesystem::path>& policyOverride,
                        std::stop_token stop)
{
    const auto start = std::chrono::steady_clock::now();
    const std::string file = experiment.file.empty() ? "<experiment>" : experiment.file.string();
    requireRunMemory(experiment);
    RunSetup setup;
    std::shared_ptr<const policy::TorchScriptPolicy> target;
    const auto policyFile = policyOverride ? policyOverride : experiment.target.policy;
    if (policyFile) {
        target = std::make_shared<const policy::TorchScriptPolicy>(
            policy::TorchScriptPolicy::load(*policyFile));
        setup.targetDescription = "policy " + policyFile->string();
        // The shape first: a policy of another environment has a spec over other predicates.
        const learn::ProductTask shape = productTaskOf(experiment, std::nullopt);
        const learn::ActionSpace actions = shape.actionSpace();
        target->requireShape(shape.envName(), shape.obsDim(),
                             actions.discrete() ? policy::ActionKind::Discrete
                                                : policy::ActionKind::Gaussian,
                             actions.size);
        if (target->info().spec)
            setup.targetSpec =
                parseTargetSpec(*target->info().spec, experiment, policyFile->string() + ": spec");
    } else if (experiment.target.spec) {
        setup.targetSpec =
            parseTargetSpec(*experiment.target.spec, experiment, file + ": target.spec");
        const LearnerConfig learner = experiment.target.learner.value_or(experiment.learner);
        const auto task = productTaskOf(experiment, setup.targetSpec);
        auto trained = trainRlPolicy(task, learner, learner.seed, stop);
        target = trained.network;
        setup.targetDescription = "trained for " + *experiment.target.spec + " (" + learner.type +
                                  ", seed " + std::to_string(learner.seed) + ")";
    } else {
        throw noTargetError(experiment);
    }
    auto evaluator =
        std::make_shared<const RolloutEvaluator>(experiment, target, setup.targetSpec, stop);
    setup.sampled = evaluator;
    setup.views = evaluator;
    setup.stateCount = evaluator->sampleSize();
    setup.evaluator = std::move(evaluator);
    setup.setupSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return setup;
}

} // namespace

InputError noTargetError(const Experiment& experiment)
{
    return InputError(
        (experiment.file.empty() ? std::string("<experiment>") : experiment.file.string()) +
        ": target: give a policy file (target.policy or --policy) or a spec (target.spec)");
}

logic::Explanation parseTargetSpec(const std::string& spec, const Experiment& experiment,
                                   const std::string& where)
{
    try {
        return logic::parseExplanation(spec, experiment.predicates);
    } catch (const logic::ParseError& e) {
        throw InputError(where + ": " + e.what());
    }
}

RunSetup prepareRun(const Experiment& experiment,
                    const std::optional<std::filesystem::path>& policyOverride,
                    std::stop_token stop)
{
    if (const ExactHooks* exact = experiment.environment.exactHooks())
        return exact->prepare(experiment, policyOverride, stop);
    return prepareSampled(experiment, policyOverride, stop);
}

} // namespace ltlens::search
