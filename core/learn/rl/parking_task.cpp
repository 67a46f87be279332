#include "parking_task.h"

#include "env/parking/parking_sim.h"
#include "feature_lookup.h"
#include "logic/formula.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>

namespace ltlens::learn {

namespace ep = env::parking;

ParkingTask::ParkingTask(std::optional<logic::Explanation> spec,
                         const logic::PredicateSet& predicates, automaton::RewardConfig reward)
    : m_spec(std::move(spec))
    , m_predicates(predicates)
    , m_reward(reward)
{
    m_featureOf = featureIndices(predicates, ep::featureNames(), "parking");
}

void ParkingTask::robustness(const ep::State& s, std::span<double> rho) const
{
    robustness(ep::featuresOf(s), rho);
}

void ParkingTask::robustness(const ep::Features& f, std::span<double> rho) const
{
    for (int i = 0; i < m_predicates.size(); ++i)
        rho[static_cast<size_t>(i)] =
            m_predicates[i].robustness(ep::featureValue(f, m_featureOf[static_cast<size_t>(i)]));
}

std::pair<double, double> ParkingTask::partRobustness(const ep::State& s) const
{
    return partRobustness(ep::featuresOf(s));
}

std::pair<double, double> ParkingTask::partRobustness(const ep::Features& f) const
{
    if (!m_spec)
        throw InputError("parking: part robustness needs a spec");
    std::array<double, 32> rho{};
    const auto span = std::span<double>(rho.data(), static_cast<size_t>(m_predicates.size()));
    robustness(f, span);
    return {logic::partRobustness(*m_spec, logic::Part::F, span),
            logic::partRobustness(*m_spec, logic::Part::G, span)};
}

std::unique_ptr<RlEnv> ParkingTask::makeEnv() const
{
    return std::make_unique<ParkingEnv>(*this);
}

ProductStep productStep(const ParkingTask& task, int q, const ep::Features& after, bool crashed)
{
    ProductStep out;
    out.q = q;
    if (task.hasSpec()) {
        const auto [rhoF, rhoG] = task.partRobustness(after);
        out.q = automaton::Fspa::stepFromParts(q, rhoF, rhoG);
        out.step.reward = automaton::transitionReward(task.reward(), q, out.q, rhoF, rhoG);
        if (crashed && q == automaton::Fspa::kPending)
            out.step.reward += automaton::environmentEndReward(task.reward(), out.q);
    }
    out.step.envEnded = crashed;
    out.step.terminated = crashed || out.q != automaton::Fspa::kPending;
    return out;
}

RlEnv::Step ParkingTask::relabel(std::span<float> next, bool envEnded) const
{
    // A stored transition always starts in the pending state: episodes end on goal or trap.
    const ProductStep p =
        productStep(*this, automaton::Fspa::kPending, ep::featuresOfObservation(next), envEnded);
    next[ep::kAutomatonOffset] = static_cast<float>(p.q);
    return p.step;
}

ParkingEnv::ParkingEnv(const ParkingTask& task)
    : m_task(task)
    , m_sim(std::make_unique<ep::ParkingSim>())
{}

ParkingEnv::~ParkingEnv() = default;

void ParkingEnv::reset(std::mt19937_64& rng, std::span<float> obs)
{
    m_state = m_sim->reset(rng);
    m_q = automaton::Fspa::kPending;
    m_crashed = false;
    ep::encodeObservation(m_state, m_q, obs);
}

void ParkingEnv::setState(const ep::State& s, int q)
{
    m_state = s;
    m_q = q;
    m_crashed = false;
}

RlEnv::Step ParkingEnv::step(std::span<const float> action, std::mt19937_64& rng,
                             std::span<float> obs)
{
    const auto r = m_sim->step(m_state, action, rng);
    m_state = r.next;
    m_crashed = r.crashed();
    const ProductStep p = productStep(m_task, m_q, ep::featuresOf(m_state), m_crashed);
    m_q = p.q;
    Step out = p.step;
    out.truncated = !out.terminated && m_state.t >= ep::kMaxSteps;
    ep::encodeObservation(m_state, m_q, obs);
    return out;
}

void ParkingEnv::achievedGoal(std::span<float> out) const
{
    const ep::Vehicle& e = m_state.ego;
    const std::array<float, ep::kGoalBlock> pose = {static_cast<float>(e.x),
                                                    static_cast<float>(e.y),
                                                    0.0f,
                                                    0.0f,
                                                    static_cast<float>(std::cos(e.heading)),
                                                    static_cast<float>(std::sin(e.heading))};
    std::copy(pose.begin(), pose.end(), out.begin());
}

} // namespace ltlens::learn
