#include "parking_sim.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace ltlens::env::parking {

namespace {

constexpr double kFrameSeconds = 1.0 / kSimulationHz;

struct Start {
    double x, y, heading;
};
// The reference code lists (30, -4) twice and never starts at (30, 4); taken as a slip, the four
// lane ends are used once each.
constexpr std::array<Start, 4> kOtherStarts = {{{-30.0, 4.0, 0.0},
                                                {-30.0, -4.0, 0.0},
                                                {30.0, -4.0, std::numbers::pi},
                                                {30.0, 4.0, std::numbers::pi}}};

b2Body* addWall(b2World& world, double x, double y, double w, double h)
{
    b2BodyDef def;
    def.type = b2_staticBody;
    def.position.Set(static_cast<float>(x), static_cast<float>(y));
    b2Body* body = world.CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(0.5 * w), static_cast<float>(0.5 * h));
    body->CreateFixture(&box, 0.0f);
    return body;
}

b2Body* addCar(b2World& world)
{
    b2BodyDef def;
    def.type = b2_dynamicBody; // contacts need one dynamic body per pair
    def.allowSleep = false;    // a sleeping body's contacts are not updated
    b2Body* body = world.CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(0.5 * kCarLength), static_cast<float>(0.5 * kCarWidth));
    b2FixtureDef fixture;
    fixture.shape = &box;
    fixture.density = 1.0f;
    fixture.isSensor = true; // the bicycle model moves the cars; Box2D only reports contacts
    body->CreateFixture(&fixture);
    return body;
}

bool touches(const b2Body* a, const b2Body* b)
{
    for (const b2ContactEdge* e = a->GetContactList(); e; e = e->next)
        if (e->other == b && e->contact->IsTouching())
            return true;
    return false;
}

bool touchesAny(const b2Body* a, const std::array<b2Body*, 4>& walls)
{
    return std::any_of(walls.begin(), walls.end(), [&](const b2Body* w) { return touches(a, w); });
}

void place(b2Body* body, const Vehicle& v)
{
    body->SetTransform(b2Vec2(static_cast<float>(v.x), static_cast<float>(v.y)),
                       static_cast<float>(v.heading));
}

} // namespace

struct ParkingSim::World {
    b2World world{b2Vec2(0.0f, 0.0f)};
    std::array<b2Body*, 4> walls{};
    b2Body* ego = nullptr;
    b2Body* other = nullptr;

    World()
    {
        const double t = kWallThickness;
        walls = {addWall(world, 0.0, kWallY, 2 * kWallX, t),
                 addWall(world, 0.0, -kWallY, 2 * kWallX, t),
                 addWall(world, kWallX, 0.0, t, 2 * kWallY), addWall(world, -kWallX, 0.0, t, 2 * kWallY)};
        ego = addCar(world);
        other = addCar(world);
    }

    ParkingSim::Contacts update(const State& s)
    {
        place(ego, s.ego);
        place(other, s.other);
        // No velocities and no gravity: the step moves nothing and only finds and updates the
        // contacts at the poses just set.
        world.Step(static_cast<float>(kFrameSeconds), 1, 1);
        return {touchesAny(ego, walls), touches(ego, other), touchesAny(other, walls)};
    }
};

ParkingSim::ParkingSim()
    : m_world(std::make_unique<World>())
{}

ParkingSim::~ParkingSim() = default;

State ParkingSim::reset(std::mt19937_64& rng)
{
    State s;
    std::uniform_real_distribution<double> heading(0.0, 2.0 * std::numbers::pi);
    s.ego.heading = heading(rng);
    s.goal = std::uniform_int_distribution<int>(0, kSpotCount - 1)(rng);
    const Start& o = kOtherStarts[std::uniform_int_distribution<size_t>(0, kOtherStarts.size() - 1)(rng)];
    s.other = {o.x, o.y, o.heading, kOtherSpeed};
    return s;
}

ParkingSim::StepResult ParkingSim::step(const State& s, std::span<const float> action,
                                        std::mt19937_64& rng)
{
    const double a0 = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
    const double a1 = std::clamp(static_cast<double>(action[1]), -1.0, 1.0);
    std::uniform_real_distribution<double> otherAcceleration(-kOtherMaxAcceleration,
                                                             kOtherMaxAcceleration);
    StepResult r;
    r.next = s;
    State& n = r.next;
    for (int frame = 0; frame < kFramesPerStep; ++frame) {
        n.ego = bicycleStep(n.ego, kMaxAcceleration * a0, kMaxSteering * a1, kFrameSeconds);
        // Drawn even after a crash, so that the draws do not depend on what the other car hit.
        const double drawn = otherAcceleration(rng);
        n.other = bicycleStep(n.other, n.otherCrashed ? -n.other.speed : drawn, 0.0, kFrameSeconds);
        const Contacts c = m_world->update(n);
        n.otherCrashed = n.otherCrashed || c.otherWall;
        if (c.egoWall || c.egoOther) {
            r.hitWall = c.egoWall;
            r.hitOther = c.egoOther;
            break;
        }
    }
    ++n.t;
    return r;
}

ParkingSim::Contacts ParkingSim::contacts(const State& s)
{
    return m_world->update(s);
}

} // namespace ltlens::env::parking
