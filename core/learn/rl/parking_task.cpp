#include "parking_task.h"

#include "env/parking/parking_sim.h"
#include "logic/formula.h"
#include "util/errors.h"

#include <algorithm>

namespace ltlens::learn {

namespace ep = env::parking;

ParkingTask::ParkingTask(std::optional<logic::Explanation> spec,
                         const logic::PredicateSet& predicates, automaton::RewardConfig reward)
    : m_spec(std::move(spec))
    , m_predicates(predicates)
    , m_reward(reward)
{
    if (predicates.size() > 32)
        throw InputError("parking: at most 32 predicates, not " +
                         std::to_string(predicates.size()));
    const auto& names = ep::featureNames();
    for (const auto& p : predicates.all()) {
        const auto it = std::find(names.begin(), names.end(), p.feature);
        if (it == names.end()) {
            std::string known;
            for (const auto& n : names)
                known += (known.empty() ? "" : ", ") + n;
            throw InputError("predicate '" + p.name + "': unknown feature '" + p.feature +
                             "' for parking (known: " + known + ")");
        }
        m_featureOf.push_back(static_cast<int>(it - names.begin()));
    }
}

void ParkingTask::robustness(const ep::State& s, std::span<double> rho) const
{
    const ep::Features f = ep::featuresOf(s);
    for (int i = 0; i < m_predicates.size(); ++i)
        rho[static_cast<size_t>(i)] =
            m_predicates[i].robustness(ep::featureValue(f, m_featureOf[static_cast<size_t>(i)]));
}

std::pair<double, double> ParkingTask::partRobustness(const ep::State& s) const
{
    if (!m_spec)
        throw InputError("parking: part robustness needs a spec");
    std::array<double, 32> rho{};
    const auto span = std::span<double>(rho.data(), static_cast<size_t>(m_predicates.size()));
    robustness(s, span);
    return {logic::partRobustness(*m_spec, logic::Part::F, span),
            logic::partRobustness(*m_spec, logic::Part::G, span)};
}

std::unique_ptr<RlEnv> ParkingTask::makeEnv() const
{
    return std::make_unique<ParkingEnv>(*this);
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
    Step out;
    if (m_task.hasSpec()) {
        const auto [rhoF, rhoG] = m_task.partRobustness(m_state);
        const int next = automaton::Fspa::stepFromParts(m_q, rhoF, rhoG);
        out.reward = automaton::transitionReward(m_task.reward(), m_q, next, rhoF, rhoG);
        m_q = next;
    }
    m_crashed = r.crashed();
    out.terminated = m_crashed || m_q != automaton::Fspa::kPending;
    out.truncated = !out.terminated && m_state.t >= ep::kMaxSteps;
    ep::encodeObservation(m_state, m_q, obs);
    return out;
}

void ParkingEnv::achievedGoal(std::span<float> out) const
{
    std::array<float, ep::kObservationSize> obs{};
    ep::encodeObservation(m_state, m_q, obs);
    std::copy_n(obs.begin() + ep::kEgoOffset, ep::kGoalBlock, out.begin());
}

} // namespace ltlens::learn
