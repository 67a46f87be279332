#include "finite_setup.h"

#include "env/registry.h"
#include "exact_evaluator.h"
#include "learn/finite_product.h"
#include "memory_estimate.h"
#include "policy/policy_file.h"
#include "run_setup.h"
#include "util/errors.h"

#include <ltlens/environment.h>

#include <chrono>
#include <cmath>

namespace ltlens::search {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& message)
{
    throw InputError(where + ": finite model: " + message);
}

void validateRows(const env::FiniteModel& m, const std::string& where)
{
    for (size_t r = 0; r + 1 < m.rowStart.size(); ++r) {
        const auto s = static_cast<int>(r / static_cast<size_t>(m.actionCount));
        const std::string row = "state " + std::to_string(s) + ", action " +
                                std::to_string(r % static_cast<size_t>(m.actionCount));
        const auto begin = m.rowStart[r], end = m.rowStart[r + 1];
        if (begin > end || end > static_cast<std::int64_t>(m.next.size()))
            fail(where, "rowStart[" + std::to_string(r) + "]: offsets must grow within next");
        if (m.terminal[static_cast<size_t>(s)] && end > begin)
            fail(where, row + ": a terminal state has outgoing mass");
        if (!m.terminal[static_cast<size_t>(s)] && end == begin)
            fail(where, row + ": a state that is not terminal has no successors");
        double sum = 0.0;
        for (auto k = begin; k < end; ++k) {
            const double p = m.probability[static_cast<size_t>(k)];
            const auto next = m.next[static_cast<size_t>(k)];
            if (!(p >= 0.0))
                fail(where, row + ": probability " + std::to_string(p) + " is negative or NaN");
            if (next < -1 || next >= m.stateCount)
                fail(where, row + ": successor " + std::to_string(next) + " is outside [-1, " +
                                std::to_string(m.stateCount) + ")");
            sum += p;
        }
        if (end > begin && std::abs(sum - 1.0) > 1e-9)
            fail(where, row + ": the probabilities sum to " + std::to_string(sum) + ", not 1");
    }
}

} // namespace

void validateFiniteModel(const env::FiniteModel& m, int featureCount, const std::string& where)
{
    if (m.stateCount < 1 || m.actionCount < 1)
        fail(where, "stateCount and actionCount must be positive");
    const auto rows = static_cast<size_t>(m.stateCount) * static_cast<size_t>(m.actionCount);
    if (m.rowStart.size() != rows + 1 || m.rowStart.front() != 0)
        fail(where, "rowStart has " + std::to_string(m.rowStart.size()) + " entries, expected " +
                        std::to_string(rows + 1) + " starting at 0");
    if (m.next.size() != m.probability.size())
        fail(where, "next and probability differ in size");
    if (m.terminal.size() != static_cast<size_t>(m.stateCount))
        fail(where, "terminal has " + std::to_string(m.terminal.size()) + " entries, expected " +
                        std::to_string(m.stateCount));
    if (m.featureCount != featureCount ||
        m.featureValues.size() != static_cast<size_t>(m.stateCount) * featureCount)
        fail(where, "featureValues must hold " + std::to_string(featureCount) +
                        " features per state (the environment's features)");
    for (size_t k = 0; k < m.featureValues.size(); ++k)
        if (std::isnan(m.featureValues[k]))
            fail(where, "feature " + std::to_string(k % static_cast<size_t>(featureCount)) +
                            " of state " + std::to_string(k / static_cast<size_t>(featureCount)) +
                            " is NaN");
    if (m.horizon < 1)
        fail(where, "horizon must be at least 1");
    double initial = 0.0;
    for (const auto& [s, p] : m.initial) {
        if (s < 0 || s >= m.stateCount || !(p >= 0.0))
            fail(where, "initial: state " + std::to_string(s) + " with probability " +
                            std::to_string(p));
        initial += p;
    }
    if (std::abs(initial - 1.0) > 1e-9)
        fail(where, "initial: the probabilities sum to " + std::to_string(initial) + ", not 1");
    validateRows(m, where);
}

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

RunSetup prepare(const Experiment& ex, const std::optional<std::filesystem::path>& policyOverride,
                 std::stop_token stop)
{
    const auto start = std::chrono::steady_clock::now();
    const std::string file = ex.file.empty() ? "<experiment>" : ex.file.string();
    const auto& environment = *ex.environment.simulator;
    const std::string& name = ex.environment.name();
    const auto model = ex.environment.finite;
    std::vector<std::string> features;
    for (const auto& f : environment.features())
        features.push_back(f.name);
    validateFiniteModel(*model, static_cast<int>(features.size()), name);
    requireRunMemory(ex);
    auto product = std::make_shared<const learn::FiniteProduct>(model, features, ex.predicates);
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

} // namespace

const ExactHooks& finiteModelHooks()
{
    static const ExactHooks hooks{&prepare, nullptr, nullptr};
    return hooks;
}

} // namespace ltlens::search
