#include "ctf_setup.h"

#include "ctf_training.h"
#include "logic/parser.h"
#include "memory_estimate.h"
#include "policy/policy_file.h"
#include "util/errors.h"

#include <chrono>
#include <cmath>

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

std::shared_ptr<const env::ctf::CtfModel> loadCtfModel(const Experiment& experiment,
                                                       std::stop_token stop)
{
    env::ctf::Map map = env::ctf::Map::load(experiment.environment.map);
    requireRunMemory(experiment, &map);
    if (stop.stop_requested())
        throw Cancelled();
    auto model = std::make_shared<const env::ctf::CtfModel>(std::move(map),
                                                            ctfRules(experiment.environment), stop);
    if (stop.stop_requested())
        throw Cancelled();
    return model;
}

bool isUniformPolicy(const Eigen::MatrixXd& logPolicy)
{
    if (logPolicy.rows() == 0 || logPolicy.cols() == 0)
        return false;
    const double uniform = -std::log(static_cast<double>(logPolicy.cols()));
    Eigen::Index count = 0;
    for (Eigen::Index s = 0; s < logPolicy.rows(); ++s)
        count += (logPolicy.row(s).array() - uniform).abs().maxCoeff() < 1e-4 ? 1 : 0;
    // "Nearly": log-probabilities within 1e-4 of uniform (a soft-VI target at a huge
    // temperature) rank candidates by noise; and a handful of states where a table policy was
    // left untrained should not hide the warning.
    return static_cast<double>(count) >= 0.99 * static_cast<double>(logPolicy.rows());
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
        throw InputError(
            file +
            ": target: give a policy file (target.policy or --policy) or a spec (target.spec)");
    }
    setup.uniformTarget = isUniformPolicy(target);
    setup.evaluator =
        std::make_shared<CtfEvaluator>(experiment, product, std::move(target), setup.targetSpec);
    setup.model = std::move(model);
    setup.product = std::move(product);
    setup.setupSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return setup;
}

} // namespace ltlens::search
