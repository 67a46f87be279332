// A point mass in a 2 m x 2 m arena, pushed by a box action (its acceleration), must reach a goal
// disc without entering obstacle discs. Everything about the layout is a setting.
//
// This file is an ltlens environment plugin: it includes only the SDK (<ltlens/...>) and the
// standard library, and builds with ltlens_add_environment (see CMakeLists.txt).

#include <ltlens/plugin.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace {

using namespace ltlens::env;

struct Disc {
    double x = 0.0;
    double y = 0.0;
    double radius = 0.1;
};

struct Settings {
    Disc goal{0.7, 0.7, 0.2};
    std::vector<Disc> obstacles{{0.0, 0.1, 0.25}, {0.45, -0.45, 0.2}};
    Disc start{-0.7, -0.7, 0.15}; // uniform in the square of half-size `radius` around (x, y)
    int maxSteps = 100;
    double dt = 0.1;           // seconds per policy step
    double acceleration = 2.0; // m/s^2 at action 1
    double damping = 0.9;      // velocity kept per step
};

constexpr double kHalf = 1.0; // the arena spans [-1, 1]^2

Disc readDisc(const nlohmann::json& j, const std::string& key, Disc fallback)
{
    if (!j.is_object())
        throw SettingsError(key + ": expected an object {x, y, radius}, got " + j.dump());
    requireKnownSettings(j, {"x", "y", "radius"});
    Disc d{setting(j, "x", fallback.x), setting(j, "y", fallback.y),
           setting(j, "radius", fallback.radius)};
    if (!(d.radius > 0.0))
        throw SettingsError(key + ".radius: must be positive, got " + std::to_string(d.radius));
    if (std::abs(d.x) > kHalf || std::abs(d.y) > kHalf)
        throw SettingsError(key + ": the centre must lie in the arena [-1, 1]^2");
    return d;
}

nlohmann::json discJson(const Disc& d)
{
    return {{"x", d.x}, {"y", d.y}, {"radius", d.radius}};
}

Settings readSettings(const nlohmann::json& j)
{
    const nlohmann::json s = j.is_null() ? nlohmann::json::object() : j;
    requireKnownSettings(s, {"goal", "obstacles", "start", "max_steps", "dt", "acceleration",
                             "damping"});
    Settings out;
    if (s.contains("goal"))
        out.goal = readDisc(s["goal"], "goal", out.goal);
    if (s.contains("start"))
        out.start = readDisc(s["start"], "start", out.start);
    if (s.contains("obstacles")) {
        const auto& list = s["obstacles"];
        if (!list.is_array())
            throw SettingsError("obstacles: expected an array of {x, y, radius}");
        out.obstacles.clear();
        for (size_t k = 0; k < list.size(); ++k)
            out.obstacles.push_back(
                readDisc(list[k], "obstacles[" + std::to_string(k) + "]", Disc{}));
    }
    out.maxSteps = setting(s, "max_steps", out.maxSteps);
    out.dt = setting(s, "dt", out.dt);
    out.acceleration = setting(s, "acceleration", out.acceleration);
    out.damping = setting(s, "damping", out.damping);
    if (out.maxSteps < 1 || out.maxSteps > 100000)
        throw SettingsError("max_steps: must be in [1, 100000]");
    if (!(out.dt > 0.0) || !(out.acceleration > 0.0) || out.damping < 0.0 || out.damping > 1.0)
        throw SettingsError("dt and acceleration must be positive, damping in [0, 1]");
    return out;
}

struct State {
    double x = 0.0, y = 0.0, vx = 0.0, vy = 0.0;
    int t = 0;
};

double nearestObstacleGap(const Settings& s, double x, double y)
{
    double gap = std::numeric_limits<double>::infinity();
    for (const Disc& o : s.obstacles)
        gap = std::min(gap, std::hypot(x - o.x, y - o.y) - o.radius);
    return std::isfinite(gap) ? gap : 10.0;
}

class PointMassSimulator final : public Simulator {
public:
    explicit PointMassSimulator(const Settings& settings)
        : m_s(settings)
    {}

    void reset(std::mt19937_64& rng) override
    {
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        m_state = {};
        m_state.x = std::clamp(m_s.start.x + m_s.start.radius * u(rng), -kHalf, kHalf);
        m_state.y = std::clamp(m_s.start.y + m_s.start.radius * u(rng), -kHalf, kHalf);
    }

    StepResult step(std::span<const float> action, std::mt19937_64& /*rng*/) override
    {
        const double before = goalDistance();
        const double ax = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
        const double ay = std::clamp(static_cast<double>(action[1]), -1.0, 1.0);
        m_state.vx = m_s.damping * m_state.vx + m_s.acceleration * ax * m_s.dt;
        m_state.vy = m_s.damping * m_state.vy + m_s.acceleration * ay * m_s.dt;
        m_state.x += m_state.vx * m_s.dt;
        m_state.y += m_state.vy * m_s.dt;
        // The walls stop the mass.
        if (std::abs(m_state.x) > kHalf) {
            m_state.x = std::copysign(kHalf, m_state.x);
            m_state.vx = 0.0;
        }
        if (std::abs(m_state.y) > kHalf) {
            m_state.y = std::copysign(kHalf, m_state.y);
            m_state.vy = 0.0;
        }
        ++m_state.t;
        StepResult out;
        out.failure = nearestObstacleGap(m_s, m_state.x, m_state.y) < 0.0;
        out.success = goalDistance() < m_s.goal.radius;
        out.ended = out.failure || out.success;
        out.reward = (before - goalDistance()) + (out.success ? 1.0 : 0.0) -
                     (out.failure ? 1.0 : 0.0);
        return out;
    }

    int time() const override { return m_state.t; }

    void observe(std::span<float> obs) const override
    {
        size_t k = 0;
        for (double v : {m_state.x, m_state.y, m_state.vx, m_state.vy, m_s.goal.x - m_state.x,
                         m_s.goal.y - m_state.y})
            obs[k++] = static_cast<float>(v);
        for (const Disc& o : m_s.obstacles) {
            obs[k++] = static_cast<float>(o.x - m_state.x);
            obs[k++] = static_cast<float>(o.y - m_state.y);
        }
    }

    void features(std::span<double> values) const override
    {
        values[0] = goalDistance();
        values[1] = nearestObstacleGap(m_s, m_state.x, m_state.y);
        values[2] = std::hypot(m_state.vx, m_state.vy);
        values[3] = kHalf - std::max(std::abs(m_state.x), std::abs(m_state.y));
    }

    std::vector<double> saveState() const override
    {
        return {m_state.x, m_state.y, m_state.vx, m_state.vy, static_cast<double>(m_state.t)};
    }

    void loadState(std::span<const double> v) override
    {
        if (v.size() != 5)
            throw SettingsError("point-mass: a state has 5 numbers");
        m_state = {v[0], v[1], v[2], v[3], static_cast<int>(v[4])};
    }

    // Scene coordinates: the arena's corner (-1, 1) at the origin, y growing downwards.
    Scene scene() const override
    {
        Scene scene;
        scene.width = scene.height = 2 * kHalf;
        const auto sx = [](double x) { return x + kHalf; };
        const auto sy = [](double y) { return kHalf - y; };
        scene.shapes.push_back(
            {Shape::Kind::Rect, "territory-none", 0, 0, scene.width, scene.height, 0, {}});
        scene.shapes.push_back({Shape::Kind::Circle, "goal", sx(m_s.goal.x), sy(m_s.goal.y),
                                m_s.goal.radius, 0, 0, "goal"});
        for (const Disc& o : m_s.obstacles)
            scene.shapes.push_back(
                {Shape::Kind::Circle, "hazard", sx(o.x), sy(o.y), o.radius, 0, 0, {}});
        const double heading = std::atan2(-m_state.vy, m_state.vx);
        scene.shapes.push_back({Shape::Kind::Circle, "agent-blue", sx(m_state.x), sy(m_state.y),
                                0.05, 0, heading, {}});
        scene.shapes.push_back({Shape::Kind::Line, "agent-blue", sx(m_state.x), sy(m_state.y),
                                m_state.vx * 0.3, -m_state.vy * 0.3, heading, {}});
        scene.caption = caption();
        return scene;
    }

    std::string caption() const override
    {
        char buf[96];
        std::snprintf(buf, sizeof buf, "mass (%.2f, %.2f) %.2f m/s, goal %.2f m", m_state.x,
                      m_state.y, std::hypot(m_state.vx, m_state.vy), goalDistance());
        return buf;
    }

private:
    double goalDistance() const { return std::hypot(m_state.x - m_s.goal.x, m_state.y - m_s.goal.y); }

    Settings m_s;
    State m_state;
};

class PointMass final : public Environment {
public:
    explicit PointMass(Settings s)
        : m_s(std::move(s))
    {}

    nlohmann::json settings() const override
    {
        nlohmann::json obstacles = nlohmann::json::array();
        for (const Disc& o : m_s.obstacles)
            obstacles.push_back(discJson(o));
        return {{"goal", discJson(m_s.goal)},   {"obstacles", obstacles},
                {"start", discJson(m_s.start)}, {"max_steps", m_s.maxSteps},
                {"dt", m_s.dt},                 {"acceleration", m_s.acceleration},
                {"damping", m_s.damping}};
    }

    std::vector<Feature> features() const override
    {
        return {{"d_goal", "m", "the mass to the goal's centre"},
                {"d_obstacle", "m", "the mass to the nearest obstacle's edge (< 0 inside one)"},
                {"speed", "m/s", "the mass's speed"},
                {"d_wall", "m", "the mass to the nearest wall"}};
    }

    int observationSize() const override
    {
        return 6 + 2 * static_cast<int>(m_s.obstacles.size());
    }
    ActionSpace actionSpace() const override
    {
        return {ActionSpace::Kind::Box, 2, {"push x", "push y"}};
    }
    int maxSteps() const override { return m_s.maxSteps; }
    std::unique_ptr<Simulator> makeSimulator() const override
    {
        return std::make_unique<PointMassSimulator>(m_s);
    }
    std::string summary() const override
    {
        return "point mass (2 m arena, goal disc, " + std::to_string(m_s.obstacles.size()) +
               " obstacles, " + std::to_string(m_s.maxSteps) + " steps)";
    }
    std::string rewardName() const override { return "progress"; }

private:
    Settings m_s;
};

std::shared_ptr<const Environment> createPointMass(const nlohmann::json& settings)
{
    return std::make_shared<const PointMass>(readSettings(settings));
}

const EnvironmentType kPointMass{"point-mass", "a point mass reaches a goal disc among obstacles",
                                 &createPointMass};

} // namespace

LTLENS_ENVIRONMENT_PLUGIN(kPointMass)
