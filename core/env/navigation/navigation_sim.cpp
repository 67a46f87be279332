#include "navigation_sim.h"

#include <algorithm>
#include <cmath>

#include <box2d/box2d.h>

namespace ltlens::env::navigation {

namespace {

constexpr double kSubstepSeconds = kStepSeconds / kSubsteps;

b2Vec2 vec(double x, double y)
{
    return b2Vec2(static_cast<float>(x), static_cast<float>(y));
}

void addWall(b2World& world, double x, double y, double w, double h)
{
    b2BodyDef def;
    def.type = b2_staticBody;
    def.position = vec(x, y);
    b2Body* body = world.CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(0.5 * w), static_cast<float>(0.5 * h));
    body->CreateFixture(&box, 0.0f);
}

b2Body* addDynamic(b2World& world, const Body& b, const b2Shape& shape, double mass, double area,
                   double linearDamping)
{
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.allowSleep = false;
    def.position = vec(b.x, b.y);
    def.angle = static_cast<float>(b.heading);
    def.linearVelocity = vec(b.vx, b.vy);
    def.angularVelocity = static_cast<float>(b.omega);
    def.linearDamping = static_cast<float>(linearDamping);
    def.angularDamping = static_cast<float>(kAngularDamping);
    b2Body* body = world.CreateBody(&def);
    b2FixtureDef fixture;
    fixture.shape = &shape;
    fixture.density = static_cast<float>(mass / area);
    fixture.friction = 0.5f;
    fixture.restitution = 0.0f;
    body->CreateFixture(&fixture);
    return body;
}

Body read(const b2Body* b)
{
    Body out;
    out.x = b->GetPosition().x;
    out.y = b->GetPosition().y;
    out.heading = b->GetAngle();
    out.vx = b->GetLinearVelocity().x;
    out.vy = b->GetLinearVelocity().y;
    out.omega = b->GetAngularVelocity();
    return out;
}

bool touches(const b2Body* a, const b2Body* b)
{
    for (const b2ContactEdge* e = a->GetContactList(); e; e = e->next)
        if (e->other == b && e->contact->IsTouching())
            return true;
    return false;
}

} // namespace

struct NavigationSim::World {
    b2World world{b2Vec2(0.0f, 0.0f)};
    b2Body* robot = nullptr;
    b2Body* vase = nullptr;

    explicit World(const State& s)
    {
        const double span = 2.0 * kArenaHalf + 2.0 * kWallThickness;
        const double c = kArenaHalf + 0.5 * kWallThickness;
        addWall(world, 0.0, c, span, kWallThickness);
        addWall(world, 0.0, -c, span, kWallThickness);
        addWall(world, c, 0.0, kWallThickness, span);
        addWall(world, -c, 0.0, kWallThickness, span);
        b2PolygonShape box;
        box.SetAsBox(static_cast<float>(0.5 * kRobotLength), static_cast<float>(0.5 * kRobotWidth));
        robot =
            addDynamic(world, s.robot, box, kRobotMass, kRobotLength * kRobotWidth, kLinearDamping);
        b2CircleShape circle;
        circle.m_radius = static_cast<float>(kVaseRadius);
        vase = addDynamic(world, s.vase, circle, kVaseMass,
                          3.14159265358979 * kVaseRadius * kVaseRadius, kVaseDamping);
    }
};

NavigationSim::NavigationSim() = default;
NavigationSim::~NavigationSim() = default;

const State& NavigationSim::reset(std::mt19937_64& rng)
{
    setState(sampleLayout(rng));
    return m_state;
}

void NavigationSim::setState(const State& s)
{
    m_state = s;
    m_world = std::make_unique<World>(s);
}

const State& NavigationSim::state() const
{
    return m_state;
}

NavigationSim::StepResult NavigationSim::step(std::span<const float> action)
{
    if (!m_world)
        setState(m_state);
    const double left = std::clamp(static_cast<double>(action[0]), -1.0, 1.0);
    const double right = std::clamp(static_cast<double>(action[1]), -1.0, 1.0);
    b2Body* robot = m_world->robot;
    const b2Vec2 v0 = robot->GetLinearVelocity();
    StepResult out;
    for (int k = 0; k < kSubsteps; ++k) {
        const b2Vec2 forward = robot->GetWorldVector(b2Vec2(1.0f, 0.0f));
        const b2Vec2 side = robot->GetWorldVector(b2Vec2(0.0f, 1.0f));
        // Wheels do not slide sideways: cancel the lateral velocity of the body.
        const float lateral = b2Dot(side, robot->GetLinearVelocity());
        robot->ApplyLinearImpulseToCenter(-robot->GetMass() * lateral * side, true);
        const float half = static_cast<float>(0.5 * kRobotWidth);
        robot->ApplyForce(static_cast<float>(kWheelForce * left) * forward,
                          robot->GetWorldPoint(b2Vec2(0.0f, half)), true);
        robot->ApplyForce(static_cast<float>(kWheelForce * right) * forward,
                          robot->GetWorldPoint(b2Vec2(0.0f, -half)), true);
        m_world->world.Step(static_cast<float>(kSubstepSeconds), 8, 3);
        out.touchedVase = out.touchedVase || touches(robot, m_world->vase);
    }
    const b2Vec2 v1 = robot->GetLinearVelocity();
    m_state.robot = read(robot);
    m_state.vase = read(m_world->vase);
    m_state.ax = (v1.x - v0.x) / kStepSeconds;
    m_state.ay = (v1.y - v0.y) / kStepSeconds;
    ++m_state.t;
    out.hazard = insideHazard(m_state);
    out.goal = atGoal(m_state);
    return out;
}

} // namespace ltlens::env::navigation
