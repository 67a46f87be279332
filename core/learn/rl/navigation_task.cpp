#include "navigation_task.h"

#include "env/navigation/navigation_sim.h"
#include "feature_lookup.h"
#include "logic/formula.h"
#include "util/errors.h"

#include <algorithm>
#include <array>

namespace ltlens::learn {

namespace en = env::navigation;

NavigationTask::NavigationTask(std::optional<logic::Explanation> spec,
                               const logic::PredicateSet& predicates,
                               automaton::RewardConfig reward, Reward kind)
    : m_spec(std::move(spec))
    , m_predicates(predicates)
    , m_reward(reward)
    , m_kind(kind)
{
    m_featureOf = featureIndices(predicates, en::featureNames(), "navigation");
}

void NavigationTask::robustness(const en::Features& f, std::span<double> rho) const
{
    for (int i = 0; i < m_predicates.size(); ++i)
        rho[static_cast<size_t>(i)] =
            m_predicates[i].robustness(en::featureValue(f, m_featureOf[static_cast<size_t>(i)]));
}

std::pair<double, double> NavigationTask::partRobustness(const en::Features& f) const
{
    if (!m_spec)
        throw InputError("navigation: part robustness needs a spec");
    std::array<double, 32> rho{};
    const auto span = std::span<double>(rho.data(), static_cast<size_t>(m_predicates.size()));
    robustness(f, span);
    return {logic::partRobustness(*m_spec, logic::Part::F, span),
            logic::partRobustness(*m_spec, logic::Part::G, span)};
}

std::unique_ptr<RlEnv> NavigationTask::makeEnv() const
{
    return std::make_unique<NavigationEnv>(*this);
}

NavigationEnv::NavigationEnv(const NavigationTask& task)
    : m_task(task)
    , m_sim(std::make_unique<en::NavigationSim>())
{}

NavigationEnv::~NavigationEnv() = default;

const en::State& NavigationEnv::state() const
{
    return m_sim->state();
}

void NavigationEnv::reset(std::mt19937_64& rng, std::span<float> obs)
{
    m_sim->reset(rng);
    m_q = automaton::Fspa::kPending;
    m_hazard = m_goal = false;
    en::encodeObservation(m_sim->state(), obs);
}

void NavigationEnv::setState(const en::State& s, int q)
{
    m_sim->setState(s);
    m_q = q;
    m_hazard = m_goal = false;
}

RlEnv::Step NavigationEnv::step(std::span<const float> action, std::mt19937_64& /*rng*/,
                                std::span<float> obs)
{
    const double before = en::featuresOf(m_sim->state()).robotGoal;
    const auto r = m_sim->step(action);
    m_hazard = r.hazard;
    m_goal = r.goal;
    const en::Features f = en::featuresOf(m_sim->state());
    Step out;
    if (m_task.rewardKind() == NavigationTask::Reward::GoalProgress) {
        out.reward = (before - f.robotGoal) + (r.goal ? 1.0 : 0.0) - (r.hazard ? 1.0 : 0.0);
    } else if (m_task.hasSpec()) {
        const auto [rhoF, rhoG] = m_task.partRobustness(f);
        const int next = automaton::Fspa::stepFromParts(m_q, rhoF, rhoG);
        out.reward = automaton::transitionReward(m_task.reward(), m_q, next, rhoF, rhoG);
        if ((r.hazard || r.goal) && m_q == automaton::Fspa::kPending)
            out.reward += automaton::environmentEndReward(m_task.reward(), next);
        m_q = next;
    }
    out.envEnded = r.hazard || r.goal;
    out.terminated = out.envEnded || m_q != automaton::Fspa::kPending;
    out.truncated = !out.terminated && m_sim->state().t >= en::kMaxSteps;
    en::encodeObservation(m_sim->state(), obs);
    return out;
}

} // namespace ltlens::learn
