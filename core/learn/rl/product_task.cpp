#include "product_task.h"

#include "feature_lookup.h"
#include "logic/formula.h"
#include "util/errors.h"

#include <array>

namespace ltlens::learn {

namespace {

std::vector<std::string> featureNamesOf(const env::Environment& environment)
{
    std::vector<std::string> names;
    for (const auto& f : environment.features())
        names.push_back(f.name);
    return names;
}

} // namespace

ProductTask::ProductTask(std::shared_ptr<const env::Environment> environment, std::string name,
                         std::optional<logic::Explanation> spec,
                         const logic::PredicateSet& predicates, automaton::RewardConfig reward,
                         Reward kind)
    : m_env(std::move(environment))
    , m_name(std::move(name))
    , m_spec(std::move(spec))
    , m_predicates(predicates)
    , m_reward(reward)
    , m_kind(kind)
{
    const auto names = featureNamesOf(*m_env);
    m_featureOf = featureIndices(predicates, names, m_name);
    m_featureCount = static_cast<int>(names.size());
    m_observesAutomaton = m_env->observesAutomaton();
    m_obsDim = m_env->observationSize() + (m_observesAutomaton ? 1 : 0);
    m_maxSteps = m_env->maxSteps();
    m_goal = m_env->goalLayout();
}

ActionSpace ProductTask::actionSpace() const
{
    return m_env->actionSpace();
}

GoalLayout ProductTask::goalLayout() const
{
    return m_goal.value_or(GoalLayout{});
}

void ProductTask::robustness(std::span<const double> features, std::span<double> rho) const
{
    for (int i = 0; i < m_predicates.size(); ++i)
        rho[static_cast<size_t>(i)] =
            m_predicates[i].robustness(features[static_cast<size_t>(m_featureOf[static_cast<size_t>(i)])]);
}

std::pair<double, double> ProductTask::partRobustness(std::span<const double> features) const
{
    if (!m_spec)
        throw InputError(m_name + ": part robustness needs a spec");
    std::array<double, 32> rho{};
    const auto span = std::span<double>(rho.data(), static_cast<size_t>(m_predicates.size()));
    robustness(features, span);
    return {logic::partRobustness(*m_spec, logic::Part::F, span),
            logic::partRobustness(*m_spec, logic::Part::G, span)};
}

ProductTask::Transition ProductTask::transition(int q, std::span<const double> featuresAfter,
                                                bool envEnded, double environmentReward) const
{
    Transition out;
    out.q = q;
    if (m_kind == Reward::Environment) {
        out.step.reward = environmentReward;
    } else if (m_spec) {
        const auto [rhoF, rhoG] = partRobustness(featuresAfter);
        out.q = automaton::Fspa::stepFromParts(q, rhoF, rhoG);
        out.step.reward = automaton::transitionReward(m_reward, q, out.q, rhoF, rhoG);
        if (envEnded && q == automaton::Fspa::kPending)
            out.step.reward += automaton::environmentEndReward(m_reward, out.q);
    }
    out.step.envEnded = envEnded;
    out.step.terminated = envEnded || out.q != automaton::Fspa::kPending;
    return out;
}

RlEnv::Step ProductTask::relabel(std::span<float> next, bool envEnded) const
{
    std::array<double, 64> buffer{};
    std::vector<double> large;
    std::span<double> features(buffer.data(), static_cast<size_t>(m_featureCount));
    if (m_featureCount > static_cast<int>(buffer.size())) {
        large.resize(static_cast<size_t>(m_featureCount));
        features = large;
    }
    m_env->featuresOfObservation(next.first(static_cast<size_t>(m_env->observationSize())),
                                 features);
    // A stored transition always starts in the pending state: episodes end on goal or trap.
    const Transition t = transition(automaton::Fspa::kPending, features, envEnded, 0.0);
    if (m_observesAutomaton)
        next[static_cast<size_t>(m_obsDim - 1)] = static_cast<float>(t.q);
    return t.step;
}

std::unique_ptr<RlEnv> ProductTask::makeEnv() const
{
    return std::make_unique<ProductEnv>(*this);
}

ProductEnv::ProductEnv(const ProductTask& task)
    : m_task(task)
    , m_sim(task.environment().makeSimulator())
    , m_features(static_cast<size_t>(task.featureCount()))
{}

void ProductEnv::observe(std::span<float> obs) const
{
    const auto n = static_cast<size_t>(m_task.environment().observationSize());
    m_sim->observe(obs.first(n));
    if (obs.size() > n)
        obs[n] = static_cast<float>(m_q);
}

void ProductEnv::reset(std::mt19937_64& rng, std::span<float> obs)
{
    m_sim->reset(rng);
    m_q = automaton::Fspa::kPending;
    m_last = {};
    m_sim->features(m_features);
    observe(obs);
}

void ProductEnv::setState(std::span<const double> state, int q, std::span<float> obs)
{
    m_sim->loadState(state);
    m_q = q;
    m_last = {};
    m_sim->features(m_features);
    observe(obs);
}

RlEnv::Step ProductEnv::step(std::span<const float> action, std::mt19937_64& rng,
                             std::span<float> obs)
{
    m_last = m_sim->step(action, rng);
    m_sim->features(m_features);
    const ProductTask::Transition t =
        m_task.transition(m_q, m_features, m_last.ended, m_last.reward);
    m_q = t.q;
    Step out = t.step;
    out.truncated = !out.terminated && m_sim->time() >= m_task.maxEpisodeSteps();
    observe(obs);
    return out;
}

} // namespace ltlens::learn
