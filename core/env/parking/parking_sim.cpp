#include "parking_sim.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace ltlens::env::parking {

namespace {

constexpr double kFrameSeconds = 1.0 / kSimulationHz;

double draw(const Range& r, std::mt19937_64& rng)
{
    if (r.min == r.max)
        return r.min;
    return std::uniform_real_distribution<double>(r.min, r.max)(rng);
}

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

    explicit World(const Layout& lot)
    {
        const double t = lot.wallThickness, x = lot.wallX, y = lot.wallY;
        walls = {addWall(world, 0.0, y, 2 * x, t), addWall(world, 0.0, -y, 2 * x, t),
                 addWall(world, x, 0.0, t, 2 * y), addWall(world, -x, 0.0, t, 2 * y)};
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

ParkingSim::ParkingSim(const Layout& lot)
    : m_lot(lot)
    , m_world(std::make_unique<World>(m_lot))
{}

ParkingSim::~ParkingSim() = default;

State ParkingSim::reset(std::mt19937_64& rng)
{
    State s;
    s.ego.x = draw(m_lot.startX, rng);
    s.ego.y = draw(m_lot.startY, rng);
    s.ego.heading = draw(m_lot.startHeading, rng);
    s.goal = m_lot.goalSpot ? *m_lot.goalSpot
                            : std::uniform_int_distribution<int>(0, m_lot.spotCount() - 1)(rng);
    const auto& starts = m_lot.otherStarts;
    const size_t k =
        starts.size() == 1 ? 0 : std::uniform_int_distribution<size_t>(0, starts.size() - 1)(rng);
    const OtherStart& o = starts[k];
    s.other = {o.x, o.y, o.heading, m_lot.otherSpeed};
    return s;
}

ParkingSim::StepResult ParkingSim::step(const State& s, std::span<const float> action,
                                        std::mt19937_64& rng)
{
    const double a0 = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
    const double a1 = std::clamp(static_cast<double>(action[1]), -1.0, 1.0);
    std::uniform_real_distribution<double> otherAcceleration(-m_lot.otherMaxAcceleration,
                                                             m_lot.otherMaxAcceleration);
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
