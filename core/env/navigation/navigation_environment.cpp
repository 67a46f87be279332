#include "navigation_environment.h"

#include "navigation_sim.h"

#include <cmath>
#include <cstdio>

namespace ltlens::env::navigation {

namespace {

constexpr int kBodySize = 6;
constexpr int kStateSize = 2 * kBodySize + 2 + 2 * kHazardCount + 3;

class NavigationSimulator final : public Simulator {
public:
    void reset(std::mt19937_64& rng) override { m_sim.reset(rng); }

    StepResult step(std::span<const float> action, std::mt19937_64& /*rng*/) override
    {
        const double before = featuresOf(m_sim.state()).robotGoal;
        const auto r = m_sim.step(action);
        const double after = featuresOf(m_sim.state()).robotGoal;
        StepResult out;
        out.ended = r.hazard || r.goal;
        out.failure = r.hazard;
        out.success = r.goal;
        out.reward = (before - after) + (r.goal ? 1.0 : 0.0) - (r.hazard ? 1.0 : 0.0);
        return out;
    }

    int time() const override { return m_sim.state().t; }
    void observe(std::span<float> obs) const override { encodeObservation(m_sim.state(), obs); }

    void features(std::span<double> values) const override
    {
        const Features f = featuresOf(m_sim.state());
        for (int i = 0; i < static_cast<int>(featureNames().size()); ++i)
            values[static_cast<size_t>(i)] = featureValue(f, i);
    }

    std::vector<double> saveState() const override { return stateVector(m_sim.state()); }
    void loadState(std::span<const double> state) override
    {
        m_sim.setState(stateFromVector(state));
    }
    Scene scene() const override { return sceneOf(m_sim.state()); }

    std::string caption() const override
    {
        const State& s = m_sim.state();
        char buf[96];
        std::snprintf(buf, sizeof buf, "robot (%.2f, %.2f) %.2f m/s, goal %.2f m", s.robot.x,
                      s.robot.y, std::hypot(s.robot.vx, s.robot.vy), featuresOf(s).robotGoal);
        return buf;
    }

private:
    NavigationSim m_sim;
};

class NavigationEnvironment final : public Environment {
public:
    nlohmann::json settings() const override { return nlohmann::json::object(); }

    std::vector<Feature> features() const override
    {
        return {{"d_robot_goal", "m", "robot centre to the goal's centre"},
                {"d_robot_hazards", "m", "robot centre to the nearest hazard's centre"},
                {"d_robot_vase", "m", "gap between the robot's body and the vase (0 touching)"}};
    }

    int observationSize() const override { return kObservationSize; }
    ActionSpace actionSpace() const override
    {
        return {ActionSpace::Kind::Box, kActionDim, {"left wheel", "right wheel"}};
    }
    int maxSteps() const override { return kMaxSteps; }
    std::unique_ptr<Simulator> makeSimulator() const override
    {
        return std::make_unique<NavigationSimulator>();
    }
    std::string summary() const override
    {
        return "navigation (3 m arena, goal, 8 hazards, a vase, " + std::to_string(kMaxSteps) +
               " steps at 20 Hz)";
    }
    std::string rewardName() const override { return "goal-progress"; }
};

std::shared_ptr<const Environment> create(const nlohmann::json& settings)
{
    return makeNavigationEnvironment(settings);
}

void writeBody(const Body& b, std::vector<double>& out)
{
    out.insert(out.end(), {b.x, b.y, b.heading, b.vx, b.vy, b.omega});
}

Body readBody(std::span<const double> v)
{
    return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

} // namespace

const EnvironmentType& navigationType()
{
    static const EnvironmentType type{
        "navigation", "a car reaches a goal among hazards and a pushable vase", &create};
    return type;
}

std::shared_ptr<const Environment> makeNavigationEnvironment(const nlohmann::json& settings)
{
    requireKnownSettings(settings.is_null() ? nlohmann::json::object() : settings, {});
    return std::make_shared<const NavigationEnvironment>();
}

std::vector<double> stateVector(const State& s)
{
    std::vector<double> out;
    out.reserve(kStateSize);
    writeBody(s.robot, out);
    writeBody(s.vase, out);
    out.insert(out.end(), {s.goal.x, s.goal.y});
    for (const Point& h : s.hazards)
        out.insert(out.end(), {h.x, h.y});
    out.insert(out.end(), {s.ax, s.ay, double(s.t)});
    return out;
}

State stateFromVector(std::span<const double> v)
{
    if (v.size() != static_cast<size_t>(kStateSize))
        throw SettingsError("navigation: a state has " + std::to_string(kStateSize) +
                            " numbers, not " + std::to_string(v.size()));
    State s;
    s.robot = readBody(v.subspan(0, kBodySize));
    s.vase = readBody(v.subspan(kBodySize, kBodySize));
    size_t k = 2 * kBodySize;
    s.goal = {v[k], v[k + 1]};
    k += 2;
    for (Point& h : s.hazards) {
        h = {v[k], v[k + 1]};
        k += 2;
    }
    s.ax = v[k];
    s.ay = v[k + 1];
    s.t = static_cast<int>(v[k + 2]);
    return s;
}

} // namespace ltlens::env::navigation
