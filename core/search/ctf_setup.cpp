#include "ctf_setup.h"

#include "ctf_training.h"
#include "logic/parser.h"
#include "policy/policy_file.h"
#include "util/errors.h"

#include <chrono>

namespace ltlens::search {

env::ctf::Rules ctfRules(const EnvironmentConfig& config)
{
    env::ctf::Rules rules;
    rules.maxSteps = config.maxSteps;
    rules.killProbability = config.killProbability;
    rules.redPolicy = config.redPolicy;
    return rules;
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

CtfSetup prepareCtf(const Experiment& experiment,
                    const std::optional<std::filesystem::path>& policyOverride,
                    std::stop_token stop)
{
    const auto start = std::chrono::steady_clock::now();
    if (experiment.environment.type != "ctf")
        throw InputError(
            (experiment.file.empty() ? std::string("<experiment>") : experiment.file.string()) +
            ": environment.type: this supports capture-the-flag only, not '" +
            experiment.environment.type + "'");
    CtfSetup setup;
    auto model = std::make_shared<env::ctf::CtfModel>(
        env::ctf::Map::load(experiment.environment.map), ctfRules(experiment.environment));
    auto product = std::make_shared<learn::CtfProduct>(*model, experiment.predicates);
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
            target = trainTabularPolicy(*product, *setup.targetSpec, learner, experiment.reward);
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
        throw InputError(
            file +
            ": target: give a policy file (target.policy or --policy) or a spec (target.spec)");
    }
    setup.evaluator =
        std::make_shared<CtfEvaluator>(experiment, product, std::move(target), setup.targetSpec);
    setup.model = std::move(model);
    setup.product = std::move(product);
    setup.setupSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return setup;
}

} // namespace ltlens::search
