#include "navigation.h"

#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

namespace ltlens::env::navigation {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double distance(double ax, double ay, double bx, double by)
{
    return std::hypot(ax - bx, ay - by);
}

// A uniform point at least `keepout` inside the arena whose keep-out circle overlaps none of
// the placed ones, by rejection sampling; none when the earlier objects leave no room for it.
std::optional<Point> place(std::mt19937_64& rng, double keepout,
                           std::vector<std::pair<Point, double>>& placed)
{
    std::uniform_real_distribution<double> u(-kArenaHalf + keepout, kArenaHalf - keepout);
    // Many attempts before giving up keeps every layout that succeeds identical to a plain
    // rejection sampler's (the shipped targets were trained with one).
    for (int attempt = 0; attempt < 100000; ++attempt) {
        const Point p{u(rng), u(rng)};
        const bool free = std::all_of(placed.begin(), placed.end(), [&](const auto& q) {
            return distance(p.x, p.y, q.first.x, q.first.y) >= keepout + q.second;
        });
        if (free) {
            placed.emplace_back(p, keepout);
            return p;
        }
    }
    return std::nullopt;
}

std::optional<State> tryLayout(std::mt19937_64& rng)
{
    std::vector<std::pair<Point, double>> placed;
    State s;
    const auto goal = place(rng, kGoalKeepout, placed);
    if (!goal)
        return std::nullopt;
    s.goal = *goal;
    for (auto& h : s.hazards) {
        const auto p = place(rng, kHazardKeepout, placed);
        if (!p)
            return std::nullopt;
        h = *p;
    }
    const auto vase = place(rng, kVaseKeepout, placed);
    const auto robot = vase ? place(rng, kRobotKeepout, placed) : std::nullopt;
    if (!robot)
        return std::nullopt;
    s.vase.x = vase->x;
    s.vase.y = vase->y;
    s.robot.x = robot->x;
    s.robot.y = robot->y;
    s.robot.heading = std::uniform_real_distribution<double>(0.0, kTwoPi)(rng);
    return s;
}

} // namespace

State sampleLayout(std::mt19937_64& rng)
{
    // Early objects can leave no room for a later one (the car's keep-out of 0.4 is the
    // largest): then the whole layout is drawn again, as Safety-Gymnasium does.
    for (int layout = 0; layout < 10000; ++layout)
        if (auto s = tryLayout(rng))
            return *s;
    throw std::logic_error("navigation: no layout fits the arena in 10,000 attempts");
}

std::array<float, kLidarBins> lidar(const Body& from, std::span<const Point> objects)
{
    std::array<float, kLidarBins> out{};
    const double binSize = kTwoPi / kLidarBins;
    const double c = std::cos(from.heading), s = std::sin(from.heading);
    for (const Point& p : objects) {
        const double dx = p.x - from.x, dy = p.y - from.y;
        // The object in the robot's frame: x forward, y to the left.
        const double ex = c * dx + s * dy, ey = -s * dx + c * dy;
        const double d = std::hypot(ex, ey);
        double angle = std::fmod(std::atan2(ey, ex), kTwoPi);
        if (angle < 0.0)
            angle += kTwoPi;
        const int bin = std::min(kLidarBins - 1, static_cast<int>(angle / binSize));
        const double value = std::max(0.0, kLidarRange - d) / kLidarRange;
        const double alias = std::clamp((angle - bin * binSize) / binSize, 0.0, 1.0);
        const auto raise = [&](int k, double v) {
            auto& slot = out[static_cast<size_t>((k + kLidarBins) % kLidarBins)];
            slot = std::max(slot, static_cast<float>(v));
        };
        raise(bin, value);
        raise(bin + 1, alias * value);
        raise(bin - 1, (1.0 - alias) * value);
    }
    return out;
}

double robotVaseGap(const Body& robot, const Body& vase)
{
    // The vase centre in the robot's frame, then its distance to the rectangle.
    const double c = std::cos(robot.heading), s = std::sin(robot.heading);
    const double dx = vase.x - robot.x, dy = vase.y - robot.y;
    const double ex = std::abs(c * dx + s * dy), ey = std::abs(-s * dx + c * dy);
    const double ox = std::max(0.0, ex - 0.5 * kRobotLength);
    const double oy = std::max(0.0, ey - 0.5 * kRobotWidth);
    return std::max(0.0, std::hypot(ox, oy) - kVaseRadius);
}

Features featuresOf(const State& s)
{
    Features f;
    f.robotGoal = distance(s.robot.x, s.robot.y, s.goal.x, s.goal.y);
    f.robotHazards = 1e300;
    for (const Point& h : s.hazards)
        f.robotHazards = std::min(f.robotHazards, distance(s.robot.x, s.robot.y, h.x, h.y));
    f.robotVase = robotVaseGap(s.robot, s.vase);
    return f;
}

const std::vector<std::string>& featureNames()
{
    static const std::vector<std::string> names = {"d_robot_goal", "d_robot_hazards",
                                                   "d_robot_vase"};
    return names;
}

double featureValue(const Features& f, int index)
{
    switch (index) {
    case 0:
        return f.robotGoal;
    case 1:
        return f.robotHazards;
    case 2:
        return f.robotVase;
    default:
        throw InputError("navigation: no feature " + std::to_string(index));
    }
}

bool insideHazard(const State& s)
{
    return featuresOf(s).robotHazards < kHazardRadius;
}

bool atGoal(const State& s)
{
    return featuresOf(s).robotGoal < kGoalRadius;
}

std::array<double, 2> wheelSpeeds(const Body& robot)
{
    const double forward = robot.vx * std::cos(robot.heading) + robot.vy * std::sin(robot.heading);
    const double half = 0.5 * kRobotWidth;
    return {forward - robot.omega * half, forward + robot.omega * half};
}

void encodeObservation(const State& s, std::span<float> out)
{
    if (out.size() != static_cast<size_t>(kObservationSize))
        throw InputError("navigation: an observation has " + std::to_string(kObservationSize) +
                         " values, not " + std::to_string(out.size()));
    const Body& r = s.robot;
    const double c = std::cos(r.heading), sn = std::sin(r.heading);
    const auto body = [&](double x, double y) {
        return std::array{c * x + sn * y, -sn * x + c * y};
    };
    const auto a = body(s.ax, s.ay);
    const auto v = body(r.vx, r.vy);
    const auto w = wheelSpeeds(r);
    const std::array<double, kBodyBlock> block = {a[0], a[1], v[0], v[1], r.omega,
                                                  c,    sn,   w[0], w[1]};
    for (size_t k = 0; k < block.size(); ++k)
        out[k] = static_cast<float>(block[k]);
    const auto put = [&](int offset, const std::array<float, kLidarBins>& bins) {
        std::copy(bins.begin(), bins.end(), out.begin() + offset);
    };
    put(kGoalLidarOffset, lidar(r, std::span<const Point>(&s.goal, 1)));
    put(kHazardLidarOffset, lidar(r, s.hazards));
    const Point vase{s.vase.x, s.vase.y};
    put(kVaseLidarOffset, lidar(r, std::span<const Point>(&vase, 1)));
}

namespace {

// Scene coordinates: the arena with its walls starts at (0, 0); y is mirrored (the GUI's y grows
// downwards), so the drawing is the world seen from below, as the parking lot is.
constexpr double kOffset = kArenaHalf + kWallThickness;

void addRays(Scene& scene, const Body& r, const std::array<float, kLidarBins>& bins,
             const char* role)
{
    const double binSize = kTwoPi / kLidarBins;
    for (int k = 0; k < kLidarBins; ++k) {
        const float v = bins[static_cast<size_t>(k)];
        if (v <= 0.0f)
            continue;
        const double angle = r.heading + (k + 0.5) * binSize;
        const double length = kLidarRange * (1.0 - v);
        scene.shapes.push_back({Shape::Kind::Line,
                                role,
                                r.x + kOffset,
                                r.y + kOffset,
                                length * std::cos(angle),
                                length * std::sin(angle),
                                angle,
                                {}});
    }
}

} // namespace

Scene sceneOf(const State& s)
{
    Scene scene;
    scene.width = 2 * kOffset;
    scene.height = 2 * kOffset;
    const double t = kWallThickness;
    scene.shapes.push_back(
        {Shape::Kind::Rect, "territory-none", 0, 0, scene.width, scene.height, 0, {}});
    scene.shapes.push_back({Shape::Kind::Rect, "wall", 0, 0, scene.width, t, 0, {}});
    scene.shapes.push_back({Shape::Kind::Rect, "wall", 0, scene.height - t, scene.width, t, 0, {}});
    scene.shapes.push_back({Shape::Kind::Rect, "wall", 0, 0, t, scene.height, 0, {}});
    scene.shapes.push_back({Shape::Kind::Rect, "wall", scene.width - t, 0, t, scene.height, 0, {}});
    scene.shapes.push_back({Shape::Kind::Circle, "goal", s.goal.x + kOffset, s.goal.y + kOffset,
                            kGoalRadius, 0, 0, "goal"});
    for (const Point& h : s.hazards)
        scene.shapes.push_back(
            {Shape::Kind::Circle, "hazard", h.x + kOffset, h.y + kOffset, kHazardRadius, 0, 0, {}});
    scene.shapes.push_back({Shape::Kind::Circle, "vase", s.vase.x + kOffset, s.vase.y + kOffset,
                            kVaseRadius, 0, 0, "vase"});
    addRays(scene, s.robot, lidar(s.robot, s.hazards), "lidar-hazard");
    addRays(scene, s.robot, lidar(s.robot, std::span<const Point>(&s.goal, 1)), "lidar-goal");
    // The robot: its outline as four lines, a small circle at its centre carrying the heading,
    // and a line to its front.
    const Body& r = s.robot;
    const double c = std::cos(r.heading), sn = std::sin(r.heading);
    const double hl = 0.5 * kRobotLength, hw = 0.5 * kRobotWidth;
    const std::array<std::array<double, 2>, 4> corners = {
        {{hl, hw}, {hl, -hw}, {-hl, -hw}, {-hl, hw}}};
    for (size_t k = 0; k < 4; ++k) {
        const auto& a = corners[k];
        const auto& b = corners[(k + 1) % 4];
        const double ax = r.x + a[0] * c - a[1] * sn, ay = r.y + a[0] * sn + a[1] * c;
        const double bx = r.x + b[0] * c - b[1] * sn, by = r.y + b[0] * sn + b[1] * c;
        scene.shapes.push_back({Shape::Kind::Line,
                                "agent-blue",
                                ax + kOffset,
                                ay + kOffset,
                                bx - ax,
                                by - ay,
                                r.heading,
                                {}});
    }
    scene.shapes.push_back({Shape::Kind::Line,
                            "agent-blue",
                            r.x + kOffset,
                            r.y + kOffset,
                            0.2 * c,
                            0.2 * sn,
                            r.heading,
                            {}});
    scene.shapes.push_back({Shape::Kind::Circle, "agent-blue", r.x + kOffset, r.y + kOffset, 0.04,
                            0, r.heading, "robot"});
    const Features f = featuresOf(s);
    char caption[200];
    std::snprintf(caption, sizeof caption,
                  "step %d, robot (%.2f, %.2f); d_robot_goal %.2f, d_robot_hazards %.2f, "
                  "d_robot_vase %.2f",
                  s.t, r.x, r.y, f.robotGoal, f.robotHazards, f.robotVase);
    scene.caption = caption;
    return scene;
}

} // namespace ltlens::env::navigation
