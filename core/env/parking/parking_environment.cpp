#include "parking_environment.h"

#include "parking_settings.h"
#include "parking_sim.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <utility>

namespace ltlens::env::parking {

namespace {

constexpr int kStateSize = 11;
constexpr int kOwnObservation = kObservationSize - 1; // the automaton's slot is ltlens's

class ParkingSimulator final : public Simulator {
public:
    explicit ParkingSimulator(const Layout& lot)
        : m_sim(lot)
    {}

    void reset(std::mt19937_64& rng) override { m_state = m_sim.reset(rng); }

    StepResult step(std::span<const float> action, std::mt19937_64& rng) override
    {
        const auto r = m_sim.step(m_state, action, rng);
        m_state = r.next;
        StepResult out;
        out.ended = out.failure = r.crashed();
        return out;
    }

    int time() const override { return m_state.t; }

    void observe(std::span<float> obs) const override
    {
        std::array<float, kObservationSize> full{};
        encodeObservation(m_state, 0.0, full, m_sim.layout());
        std::copy_n(full.begin(), kOwnObservation, obs.begin());
    }

    void features(std::span<double> values) const override
    {
        const Features f = featuresOf(m_state, m_sim.layout());
        for (int i = 0; i < static_cast<int>(featureNames().size()); ++i)
            values[static_cast<size_t>(i)] = featureValue(f, i);
    }

    std::vector<double> saveState() const override { return stateVector(m_state); }
    void loadState(std::span<const double> state) override { m_state = stateFromVector(state); }
    Scene scene() const override { return sceneOf(m_state, m_sim.layout()); }

    std::string caption() const override
    {
        char buf[96];
        std::snprintf(buf, sizeof buf, "ego (%.1f, %.1f) %.1f m/s", m_state.ego.x, m_state.ego.y,
                      m_state.ego.speed);
        return buf;
    }

    // The ego car's pose in the goal block's form, with zero velocity, so that relabelled goals
    // look like real ones.
    void achievedGoal(std::span<float> out) const override
    {
        const Vehicle& e = m_state.ego;
        const std::array<float, kGoalBlock> pose = {static_cast<float>(e.x),
                                                    static_cast<float>(e.y),
                                                    0.0f,
                                                    0.0f,
                                                    static_cast<float>(std::cos(e.heading)),
                                                    static_cast<float>(std::sin(e.heading))};
        std::copy(pose.begin(), pose.end(), out.begin());
    }

private:
    ParkingSim m_sim;
    State m_state;
};

class ParkingEnvironment final : public Environment {
public:
    explicit ParkingEnvironment(Layout lot)
        : m_lot(std::move(lot))
    {}

    nlohmann::json settings() const override { return layoutJson(m_lot); }

    std::vector<Feature> features() const override
    {
        return {{"d_ego_goal", "m", "ego car centre to the goal spot's centre"},
                {"d_ego_other", "m", "ego car centre to the other car's centre"},
                {"d_ego_wall", "m", "ego car centre to the nearest wall's centre line"},
                {"d_ego_other_gap", "m", "gap between the two cars' bodies (0 when touching)"}};
    }

    int observationSize() const override { return kOwnObservation; }
    ActionSpace actionSpace() const override
    {
        return {ActionSpace::Kind::Box, kActionDim, {"acceleration", "steering"}};
    }
    int maxSteps() const override { return kMaxSteps; }
    std::unique_ptr<Simulator> makeSimulator() const override
    {
        return std::make_unique<ParkingSimulator>(m_lot);
    }
    std::string summary() const override
    {
        const std::string goal =
            m_lot.goalSpot ? "goal spot " + std::to_string(*m_lot.goalSpot) : "a random goal spot";
        return "parking (" + std::to_string(m_lot.spotCount()) + " spots, " + goal +
               ", one other car, " + std::to_string(kMaxSteps) + " steps at 5 Hz)";
    }
    bool observesAutomaton() const override { return true; }
    std::optional<GoalLayout> goalLayout() const override
    {
        return GoalLayout{kGoalOffset, kGoalBlock};
    }
    void featuresOfObservation(std::span<const float> obs,
                               std::span<double> values) const override
    {
        std::array<float, kObservationSize> full{};
        std::copy_n(obs.begin(), kOwnObservation, full.begin());
        const Features f = parking::featuresOfObservation(full, m_lot);
        for (int i = 0; i < static_cast<int>(featureNames().size()); ++i)
            values[static_cast<size_t>(i)] = featureValue(f, i);
    }

private:
    Layout m_lot;
};

std::shared_ptr<const Environment> create(const nlohmann::json& settings)
{
    return makeParkingEnvironment(settings);
}

} // namespace

const EnvironmentType& parkingType()
{
    static const EnvironmentType type{
        "parking", "a car parks in a spot of a walled lot while another car drives by", &create};
    return type;
}

std::shared_ptr<const Environment> makeParkingEnvironment(const nlohmann::json& settings)
{
    return std::make_shared<const ParkingEnvironment>(readLayout(settings));
}

std::vector<double> stateVector(const State& s)
{
    return {s.ego.x,    s.ego.y,     s.ego.heading,    s.ego.speed,
            s.other.x,  s.other.y,   s.other.heading,  s.other.speed,
            double(s.goal), double(s.t), s.otherCrashed ? 1.0 : 0.0};
}

State stateFromVector(std::span<const double> v)
{
    if (v.size() != static_cast<size_t>(kStateSize))
        throw SettingsError("parking: a state has " + std::to_string(kStateSize) +
                            " numbers, not " + std::to_string(v.size()));
    State s;
    s.ego = {v[0], v[1], v[2], v[3]};
    s.other = {v[4], v[5], v[6], v[7]};
    s.goal = static_cast<int>(v[8]);
    s.t = static_cast<int>(v[9]);
    s.otherCrashed = v[10] != 0.0;
    return s;
}

} // namespace ltlens::env::parking
