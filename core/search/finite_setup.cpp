#include "finite_setup.h"

#include "env/finite_model_check.h"
#include "env/registry.h"
#include "exact_evaluator.h"
#include "learn/finite_product.h"
#include "memory_estimate.h"
#include "policy/policy_file.h"
#include "policy/state_table.h"
#include "run_setup.h"
#include "util/errors.h"

#include <ltlens/environment.h>

#include <chrono>
#include <cmath>

namespace ltlens::search {

namespace {

// The explorer's views of the model's states.
class FiniteViews final : public StateViews {
public:
    FiniteViews(std::shared_ptr<const learn::FiniteProduct> product,
                std::vector<std::string> actions)
        : m_product(std::move(product))
        , m_actions(std::move(actions))
    {}
    std::string describeState(int s) const override
    {
        const auto& m = m_product->model();
        return m.caption ? m.caption(s) : "state " + std::to_string(s);
    }
    env::Scene sceneOfState(int s) const override
    {
        const auto& m = m_product->model();
        return m.scene ? m.scene(s) : env::Scene{};
    }
    void predicateRobustness(int s, std::span<double> rho) const override
    {
        for (size_t i = 0; i < rho.size(); ++i)
            rho[i] = m_product->robustness(s, static_cast<int>(i));
    }
    std::vector<std::string> actionNames() const override { return m_actions; }
    bool discreteActions() const override { return true; }

private:
    std::shared_ptr<const learn::FiniteProduct> m_product;
    std::vector<std::string> m_actions;
};

// The target's log-probabilities on every state: a policy file read through the model's
// observations.
Eigen::MatrixXd policyOnEveryState(const policy::TorchScriptPolicy& policy,
                                   const env::Environment& environment,
                                   const env::FiniteModel& model, const std::string& name)
{
    // A table made for a finite model is read by state index, whatever the observation.
    if (policy::stateTableStates(policy))
        return policy::stateTableLogPolicy(policy, name, model.stateCount, model.actionCount);
    policy.requireShape(name, environment.observationSize(), policy::ActionKind::Discrete,
                        model.actionCount);
    if (!model.observe)
        throw InputError(policy.info().file + ": the finite model of " + name +
                         " gives no observations, so a policy file cannot be read on its states");
    policy::ObservationBatch obs(model.stateCount, environment.observationSize());
    for (int s = 0; s < model.stateCount; ++s)
        model.observe(s, std::span<float>(obs.row(s).data(),
                                          static_cast<size_t>(environment.observationSize())));
    return policy.logProbabilities(obs);
}

// The model checked, and its product with the experiment's predicates.
std::shared_ptr<const learn::FiniteProduct> productOf(const Experiment& ex)
{
    const auto& environment = *ex.environment.simulator;
    const auto model = ex.environment.finite;
    std::vector<std::string> features;
    for (const auto& f : environment.features())
        features.push_back(f.name);
    env::validateFiniteModel(*model, static_cast<int>(features.size()), ex.environment.name());
    const double states = model->stateCount, rows = states * model->actionCount;
    // Q, the policy and the solver's buffers per row; values, labels and visits per state.
    requireRunMemory(ex, {{(ex.file.empty() ? std::string("<experiment>") : ex.file.string()) +
                               ": environment",
                           "soft value iteration on the finite model",
                           8.0 * (6.0 * rows + 8.0 * states)}});
    return std::make_shared<const learn::FiniteProduct>(model, features, ex.predicates);
}

RunSetup prepare(const Experiment& ex, const std::optional<std::filesystem::path>& policyOverride,
                 std::stop_token stop)
{
    const auto start = std::chrono::steady_clock::now();
    const std::string file = ex.file.empty() ? "<experiment>" : ex.file.string();
    const auto& environment = *ex.environment.simulator;
    const std::string& name = ex.environment.name();
    const auto model = ex.environment.finite;
    auto product = productOf(ex);
    RunSetup setup;
    Eigen::MatrixXd target;
    const auto policyFile = policyOverride ? policyOverride : ex.target.policy;
    if (policyFile) {
        const auto policy = policy::TorchScriptPolicy::load(*policyFile);
        target = policyOnEveryState(policy, environment, *model, name);
        setup.targetDescription = "policy " + policyFile->string();
        if (policy.info().spec)
            setup.targetSpec =
                parseTargetSpec(*policy.info().spec, ex, policyFile->string() + ": spec");
    } else if (ex.target.spec) {
        setup.targetSpec = parseTargetSpec(*ex.target.spec, ex, file + ": target.spec");
        const LearnerConfig learner = ex.target.learner.value_or(ex.learner);
        if (learner.type != "soft-vi")
            throw InputError(file + ": target.learner.type: " + name +
                             "'s finite model is solved by soft-vi, not " + learner.type);
        target = trainTabularPolicy(*product, *setup.targetSpec, learner, ex.reward, nullptr, stop);
        setup.targetDescription = "trained for " + *ex.target.spec + " (soft-vi, temperature " +
                                  std::to_string(learner.temperature) + ")";
    } else {
        throw noTargetError(ex);
    }
    setup.uniformTarget = isUniformPolicy(target);
    setup.evaluator =
        std::make_shared<ExactEvaluator>(ex, product, std::move(target), setup.targetSpec);
    setup.stateCount = model->stateCount;
    setup.views = std::make_shared<const FiniteViews>(
        product, env::actionLabels(environment.actionSpace()));
    setup.setupSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return setup;
}

// train-target: the exact soft-optimal policy of the spec, written as a table policy.
ExactTarget trainTarget(const Experiment& ex, const logic::Explanation& spec,
                        const std::string& canonical, const learn::ProgressCallback& /*progress*/,
                        std::stop_token stop)
{
    const auto start = std::chrono::steady_clock::now();
    const std::string& name = ex.environment.name();
    if (ex.learner.type != "soft-vi")
        throw InputError((ex.file.empty() ? std::string("<experiment>") : ex.file.string()) +
                         ": learner.type: " + name + "'s finite model is solved by soft-vi, not " +
                         ex.learner.type);
    const auto product = productOf(ex);
    learn::FixedPointStats solveStats;
    auto logPolicy = std::make_shared<const Eigen::MatrixXd>(
        trainTabularPolicy(*product, spec, ex.learner, ex.reward, &solveStats, stop));
    const auto episode = product->episodeStats(product->label(spec, ex.reward), *logPolicy);
    ExactTarget out;
    out.stats.updates = solveStats.iterations;
    out.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.stats.curve.emplace_back();
    out.stats.curve.back().valueLoss = solveStats.residual;
    out.expectedReturn = episode.expectedReturn;
    out.goalProbability = episode.goalProbability;
    out.trapProbability = episode.trapProbability;
    out.meanLength = episode.meanLength;
    out.save = [name, logPolicy, canonical](const std::filesystem::path& file,
                                            policy::TorchScriptPolicy::Format format) {
        policy::saveStateTablePolicy(file, name, *logPolicy, canonical, format);
    };
    return out;
}

} // namespace

const ExactHooks& finiteModelHooks()
{
    static const ExactHooks hooks{&prepare, &trainTarget, nullptr};
    return hooks;
}

} // namespace ltlens::search
