#include "parking.h"

#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace ltlens::env::parking {

const Layout& paperLayout()
{
    static const Layout lot;
    return lot;
}

Spot spot(int k, const Layout& lot)
{
    if (k < 0 || k >= lot.spotCount())
        throw InputError("parking: no spot " + std::to_string(k) + " (0 to " +
                         std::to_string(lot.spotCount() - 1) + ")");
    const int column = k % lot.spotsPerSide;
    const bool above = k < lot.spotsPerSide;
    const double middle = 0.5 * (lot.spotInner + lot.spotOuter);
    // In the paper's lot every term is a small integer, so this gives the same doubles as the
    // fixed lot's (column - 6) * 4 - 2.
    return {lot.spotFirstX + column * lot.spotSpacing, above ? middle : -middle,
            above ? std::numbers::pi / 2 : -std::numbers::pi / 2};
}

Vehicle bicycleStep(const Vehicle& v, double acceleration, double steering, double dt)
{
    // As highway-env: the limit acts through the acceleration. Above it, the acceleration is at
    // most (limit - speed), which pulls the speed back over the next frames.
    if (v.speed > kMaxSpeed)
        acceleration = std::min(acceleration, kMaxSpeed - v.speed);
    else if (v.speed < -kMaxSpeed)
        acceleration = std::max(acceleration, -kMaxSpeed - v.speed);
    const double beta = std::atan(0.5 * std::tan(steering));
    Vehicle n = v;
    n.x += v.speed * std::cos(v.heading + beta) * dt;
    n.y += v.speed * std::sin(v.heading + beta) * dt;
    n.heading += v.speed * std::sin(beta) / (0.5 * kCarLength) * dt;
    n.speed += acceleration * dt;
    return n;
}

namespace {

// A car's outline from its centre and heading.
struct Pose {
    double x, y, c, s; // centre, cos and sin of the heading
};

std::array<std::array<double, 2>, 4> corners(const Pose& p)
{
    const double hl = 0.5 * kCarLength, hw = 0.5 * kCarWidth;
    std::array<std::array<double, 2>, 4> out{};
    const double sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1};
    for (int k = 0; k < 4; ++k)
        out[static_cast<size_t>(k)] = {p.x + sx[k] * hl * p.c - sy[k] * hw * p.s,
                                       p.y + sx[k] * hl * p.s + sy[k] * hw * p.c};
    return out;
}

// Separating axes: the two rectangles overlap when no edge normal of either separates them.
bool overlap(const std::array<std::array<double, 2>, 4>& a,
             const std::array<std::array<double, 2>, 4>& b)
{
    for (const auto* poly : {&a, &b})
        for (int k = 0; k < 2; ++k) {
            const auto& p0 = (*poly)[static_cast<size_t>(k)];
            const auto& p1 = (*poly)[static_cast<size_t>(k + 1)];
            const double nx = p1[1] - p0[1], ny = p0[0] - p1[0];
            double minA = 1e300, maxA = -1e300, minB = 1e300, maxB = -1e300;
            for (const auto& q : a) {
                minA = std::min(minA, nx * q[0] + ny * q[1]);
                maxA = std::max(maxA, nx * q[0] + ny * q[1]);
            }
            for (const auto& q : b) {
                minB = std::min(minB, nx * q[0] + ny * q[1]);
                maxB = std::max(maxB, nx * q[0] + ny * q[1]);
            }
            if (maxA < minB || maxB < minA)
                return false;
        }
    return true;
}

double pointSegment(const std::array<double, 2>& p, const std::array<double, 2>& a,
                    const std::array<double, 2>& b)
{
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double t =
        std::clamp(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
    return std::hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

// Two disjoint convex polygons are closest at a vertex of one and an edge of the other.
double gap(const Pose& p, const Pose& q)
{
    const auto a = corners(p), b = corners(q);
    if (overlap(a, b))
        return 0.0;
    double best = 1e300;
    for (const auto* from : {&a, &b}) {
        const auto& to = from == &a ? b : a;
        for (const auto& v : *from)
            for (size_t k = 0; k < 4; ++k)
                best = std::min(best, pointSegment(v, to[k], to[(k + 1) % 4]));
    }
    return best;
}

Pose poseOf(const Vehicle& v)
{
    return {v.x, v.y, std::cos(v.heading), std::sin(v.heading)};
}

double wallDistance(double x, double y, const Layout& lot)
{
    return std::min({std::abs(x + lot.wallX), std::abs(x - lot.wallX), std::abs(y + lot.wallY),
                     std::abs(y - lot.wallY)});
}

} // namespace

double carGap(const Vehicle& a, const Vehicle& b)
{
    return gap(poseOf(a), poseOf(b));
}

Features featuresOf(const State& s, const Layout& lot)
{
    const Spot g = spot(s.goal, lot);
    Features f;
    f.egoGoal = std::hypot(s.ego.x - g.x, s.ego.y - g.y);
    f.egoOther = std::hypot(s.other.x - s.ego.x, s.other.y - s.ego.y);
    f.egoWall = wallDistance(s.ego.x, s.ego.y, lot);
    f.egoOtherGap = carGap(s.ego, s.other);
    return f;
}

Features featuresOfObservation(std::span<const float> obs, const Layout& lot)
{
    if (obs.size() != static_cast<size_t>(kObservationSize))
        throw InputError("parking: an observation has " + std::to_string(kObservationSize) +
                         " values, not " + std::to_string(obs.size()));
    const auto at = [&](int i) { return static_cast<double>(obs[static_cast<size_t>(i)]); };
    Features f;
    f.egoGoal =
        std::hypot(at(kEgoOffset) - at(kGoalOffset), at(kEgoOffset + 1) - at(kGoalOffset + 1));
    f.egoOther = std::hypot(at(kOtherOffset), at(kOtherOffset + 1));
    f.egoWall = wallDistance(at(kEgoOffset), at(kEgoOffset + 1), lot);
    const Pose ego{at(kEgoOffset), at(kEgoOffset + 1), at(kEgoOffset + 4), at(kEgoOffset + 5)};
    f.egoOtherGap = gap(ego, {ego.x + at(kOtherOffset), ego.y + at(kOtherOffset + 1),
                              at(kOtherOffset + 4), at(kOtherOffset + 5)});
    return f;
}

const std::vector<std::string>& featureNames()
{
    static const std::vector<std::string> names = {"d_ego_goal", "d_ego_other", "d_ego_wall",
                                                   "d_ego_other_gap"};
    return names;
}

double featureValue(const Features& f, int index)
{
    switch (index) {
    case 0:
        return f.egoGoal;
    case 1:
        return f.egoOther;
    case 2:
        return f.egoWall;
    case 3:
        return f.egoOtherGap;
    default:
        throw InputError("parking: no feature " + std::to_string(index));
    }
}

void encodeObservation(const State& s, double automatonState, std::span<float> out,
                       const Layout& lot)
{
    if (out.size() != static_cast<size_t>(kObservationSize))
        throw InputError("parking: an observation has " + std::to_string(kObservationSize) +
                         " values, not " + std::to_string(out.size()));
    const auto vx = [](const Vehicle& v) { return v.speed * std::cos(v.heading); };
    const auto vy = [](const Vehicle& v) { return v.speed * std::sin(v.heading); };
    const auto put = [&](int offset, std::array<double, 6> values) {
        for (int k = 0; k < 6; ++k)
            out[static_cast<size_t>(offset + k)] =
                static_cast<float>(values[static_cast<size_t>(k)]);
    };
    const Vehicle& e = s.ego;
    const Vehicle& o = s.other;
    put(kOtherOffset, {o.x - e.x, o.y - e.y, (vx(o) - vx(e)) / kVelocityScale,
                       (vy(o) - vy(e)) / kVelocityScale, std::cos(o.heading), std::sin(o.heading)});
    put(kEgoOffset, {e.x, e.y, vx(e) / kVelocityScale, vy(e) / kVelocityScale, std::cos(e.heading),
                     std::sin(e.heading)});
    const Spot g = spot(s.goal, lot);
    put(kGoalOffset, {g.x, g.y, 0.0, 0.0, std::cos(g.heading), std::sin(g.heading)});
    out[kAutomatonOffset] = static_cast<float>(automatonState);
}

namespace {

// Scene coordinates: shifted by the walls' outer faces (35.5, 21.5 in the paper's lot), so that
// the lot with its walls starts at (0, 0). The GUI's y grows downwards, so the lot is drawn
// mirrored; spots above the lane appear below it.
struct Offset {
    double x, y;
};

Offset offsetOf(const Layout& lot)
{
    return {lot.wallX + 0.5 * lot.wallThickness, lot.wallY + 0.5 * lot.wallThickness};
}

// addCar draws in the paper lot's scene coordinates, and sceneOf moves the cars to another
// lot's: with the offset a compile-time constant the compiler contracts the outline's
// arithmetic into FMAs as it did before the lot had settings, so the paper's drawing keeps its
// last bits.
constexpr double kPaperOffsetX = kWallX + 0.5 * kWallThickness;
constexpr double kPaperOffsetY = kWallY + 0.5 * kWallThickness;

void addCar(Scene& scene, const Vehicle& v, const char* role, const char* label)
{
    // A car is a rotated rectangle; Scene rects are axis-aligned, so it is drawn as its outline
    // of four lines plus a circle at its centre that carries the heading and the label.
    const double c = std::cos(v.heading), s = std::sin(v.heading);
    const double hl = 0.5 * kCarLength, hw = 0.5 * kCarWidth;
    const std::array<std::array<double, 2>, 4> corners = {
        {{hl, hw}, {hl, -hw}, {-hl, -hw}, {-hl, hw}}};
    for (size_t k = 0; k < 4; ++k) {
        const auto& a = corners[k];
        const auto& b = corners[(k + 1) % 4];
        const double ax = v.x + a[0] * c - a[1] * s, ay = v.y + a[0] * s + a[1] * c;
        const double bx = v.x + b[0] * c - b[1] * s, by = v.y + b[0] * s + b[1] * c;
        scene.shapes.push_back({Shape::Kind::Line,
                                role,
                                ax + kPaperOffsetX,
                                ay + kPaperOffsetY,
                                bx - ax,
                                by - ay,
                                v.heading,
                                {}});
    }
    scene.shapes.push_back({Shape::Kind::Circle, role, v.x + kPaperOffsetX, v.y + kPaperOffsetY,
                            0.9, 0.0, v.heading, label});
}

} // namespace

Scene sceneOf(const State& s, const Layout& lot)
{
    const Offset offset = offsetOf(lot);
    Scene scene;
    scene.width = 2 * offset.x;
    scene.height = 2 * offset.y;
    const double t = lot.wallThickness;
    scene.shapes.push_back(
        {Shape::Kind::Rect, "territory-none", 0, 0, scene.width, scene.height, 0, {}});
    scene.shapes.push_back({Shape::Kind::Rect, "wall", 0, 0, scene.width, t, 0, {}});
    scene.shapes.push_back({Shape::Kind::Rect, "wall", 0, scene.height - t, scene.width, t, 0, {}});
    scene.shapes.push_back({Shape::Kind::Rect, "wall", 0, 0, t, scene.height, 0, {}});
    scene.shapes.push_back({Shape::Kind::Rect, "wall", scene.width - t, 0, t, scene.height, 0, {}});
    const double depth = lot.spotOuter - lot.spotInner;
    for (int k = 0; k < lot.spotCount(); ++k) {
        const Spot p = spot(k, lot);
        const bool goal = k == s.goal;
        scene.shapes.push_back({Shape::Kind::Rect, goal ? "goal" : "spot",
                                p.x - 0.5 * lot.spotWidth + offset.x, p.y - 0.5 * depth + offset.y,
                                lot.spotWidth, depth, p.heading, goal ? "goal" : ""});
    }
    const size_t cars = scene.shapes.size();
    addCar(scene, s.other, "agent-red", "other");
    addCar(scene, s.ego, "agent-blue", "ego");
    if (offset.x != kPaperOffsetX || offset.y != kPaperOffsetY)
        for (size_t k = cars; k < scene.shapes.size(); ++k) {
            scene.shapes[k].x += offset.x - kPaperOffsetX;
            scene.shapes[k].y += offset.y - kPaperOffsetY;
        }
    const Features f = featuresOf(s, lot);
    char caption[160];
    std::snprintf(caption, sizeof caption,
                  "step %d, ego (%.1f, %.1f) %.1f m/s; d_ego_goal %.2f, d_ego_other %.2f, "
                  "d_ego_wall %.2f",
                  s.t, s.ego.x, s.ego.y, s.ego.speed, f.egoGoal, f.egoOther, f.egoWall);
    scene.caption = caption;
    return scene;
}

} // namespace ltlens::env::parking
