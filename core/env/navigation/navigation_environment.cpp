#include "navigation_environment.h"

#include "navigation_sim.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>

namespace ltlens::env::navigation {

namespace {

constexpr int kBodySize = 6;

// The arena's layout as settings. By default every episode draws a new one (the paper's); a
// layout seed fixes the goal, the hazards and the vase to the layout drawn from it, and explicit
// positions fix each of them. The robot's start stays random, clear of whatever is fixed.
struct Arena {
    std::optional<std::uint64_t> layoutSeed;
    std::optional<Point> goal;
    std::optional<std::array<Point, kHazardCount>> hazards;
    std::optional<Point> vase;
    bool fixed() const { return layoutSeed || goal || hazards || vase; }
};

Point readPoint(const nlohmann::json& j, const std::string& key, double radius)
{
    if (!j.is_object())
        throw SettingsError(key + ": expected an object {x, y}, got " + j.dump());
    requireKnownSettings(j, {"x", "y"});
    if (!j.contains("x") || !j.contains("y"))
        throw SettingsError(key + ": give both x and y");
    const Point p{setting(j, "x", 0.0), setting(j, "y", 0.0)};
    const double limit = kArenaHalf - radius;
    if (std::abs(p.x) > limit || std::abs(p.y) > limit)
        throw SettingsError(key + ": (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
                            ") lies outside the arena (|x|, |y| <= " + std::to_string(limit) +
                            " for this object)");
    return p;
}

Arena readArena(const nlohmann::json& given)
{
    const nlohmann::json j = given.is_null() ? nlohmann::json::object() : given;
    requireKnownSettings(j, {"layout_seed", "goal", "hazards", "vase"});
    Arena a;
    if (j.contains("layout_seed")) {
        if (!j["layout_seed"].is_number_integer() || j["layout_seed"].get<long long>() < 0)
            throw SettingsError("layout_seed: expected a non-negative integer, got " +
                                j["layout_seed"].dump());
        a.layoutSeed = j["layout_seed"].get<std::uint64_t>();
    }
    if (j.contains("goal"))
        a.goal = readPoint(j["goal"], "goal", kGoalRadius);
    if (j.contains("vase"))
        a.vase = readPoint(j["vase"], "vase", kVaseRadius);
    if (j.contains("hazards")) {
        const auto& list = j["hazards"];
        if (!list.is_array() || list.size() != static_cast<size_t>(kHazardCount))
            throw SettingsError("hazards: expected an array of " + std::to_string(kHazardCount) +
                                " points {x, y}");
        std::array<Point, kHazardCount> h{};
        for (size_t k = 0; k < h.size(); ++k)
            h[k] = readPoint(list[k], "hazards[" + std::to_string(k) + "]", kHazardRadius);
        a.hazards = h;
    }
    return a;
}

nlohmann::json pointJson(const Point& p)
{
    return {{"x", p.x}, {"y", p.y}};
}

nlohmann::json arenaJson(const Arena& a)
{
    nlohmann::json out = nlohmann::json::object();
    if (a.layoutSeed)
        out["layout_seed"] = *a.layoutSeed;
    if (a.goal)
        out["goal"] = pointJson(*a.goal);
    if (a.vase)
        out["vase"] = pointJson(*a.vase);
    if (a.hazards) {
        out["hazards"] = nlohmann::json::array();
        for (const Point& h : *a.hazards)
            out["hazards"].push_back(pointJson(h));
    }
    return out;
}

// featuresOf(s).robotGoal without the other features: the reward needs it twice a step.
double goalDistance(const State& s)
{
    return std::hypot(s.robot.x - s.goal.x, s.robot.y - s.goal.y);
}

// Keep-outs of the robot's start from the fixed objects, Safety-Gymnasium's as in sampleLayout.
bool robotClear(const State& s)
{
    const auto clear = [&](const Point& p, double keepout) {
        return std::hypot(s.robot.x - p.x, s.robot.y - p.y) >= kRobotKeepout + keepout;
    };
    if (!clear(s.goal, kGoalKeepout) || !clear({s.vase.x, s.vase.y}, kVaseKeepout))
        return false;
    for (const Point& h : s.hazards)
        if (!clear(h, kHazardKeepout))
            return false;
    return true;
}
constexpr int kStateSize = 2 * kBodySize + 2 + 2 * kHazardCount + 3;

class NavigationSimulator final : public Simulator {
public:
    explicit NavigationSimulator(const Arena& arena)
        : m_arena(arena)
    {
        if (arena.layoutSeed) {
            std::mt19937_64 layoutRng(*arena.layoutSeed);
            m_base = sampleLayout(layoutRng);
        }
    }

    void reset(std::mt19937_64& rng) override
    {
        if (!m_arena.fixed()) {
            m_sim.reset(rng); // the paper's: a new layout every episode
            return;
        }
        State s = sampleLayout(rng);
        fix(s);
        for (int attempt = 0; !robotClear(s); ++attempt) {
            if (attempt == 10000)
                throw SettingsError("the fixed layout leaves no room for the robot's start");
            s.robot = sampleLayout(rng).robot;
        }
        m_sim.setState(s);
    }

    StepResult step(std::span<const float> action, std::mt19937_64& /*rng*/) override
    {
        const double before = goalDistance(m_sim.state());
        const auto r = m_sim.step(action);
        const double after = goalDistance(m_sim.state());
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
    void fix(State& s) const
    {
        if (m_base) {
            s.goal = m_base->goal;
            s.hazards = m_base->hazards;
            s.vase = m_base->vase;
        }
        if (m_arena.goal)
            s.goal = *m_arena.goal;
        if (m_arena.hazards)
            s.hazards = *m_arena.hazards;
        if (m_arena.vase) {
            s.vase = {};
            s.vase.x = m_arena.vase->x;
            s.vase.y = m_arena.vase->y;
        }
    }

    Arena m_arena;
    std::optional<State> m_base;
    NavigationSim m_sim;
};

class NavigationEnvironment final : public Environment {
public:
    explicit NavigationEnvironment(Arena arena)
        : m_arena(std::move(arena))
    {}
    nlohmann::json settings() const override { return arenaJson(m_arena); }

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
        return std::make_unique<NavigationSimulator>(m_arena);
    }
    std::string summary() const override
    {
        return "navigation (3 m arena, goal, 8 hazards, a vase, " + std::to_string(kMaxSteps) +
               " steps at 20 Hz; " +
               (m_arena.fixed() ? "a fixed layout" : "a new layout every episode") + ")";
    }
    std::string rewardName() const override { return "goal-progress"; }

private:
    Arena m_arena;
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
    return std::make_shared<const NavigationEnvironment>(readArena(settings));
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
