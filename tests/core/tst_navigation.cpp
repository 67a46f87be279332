// Navigation on Box2D: placement, the pseudo-lidars against geometry, features, hazard entry,
// vase contact, the car's wheel dynamics, the observation layout and determinism for a seed.
#include "env/navigation/navigation.h"
#include "env/navigation/navigation_sim.h"
#include "env/navigation/navigation_environment.h"
#include "learn/rl/product_task.h"
#include "logic/parser.h"
#include "util/errors.h"

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include <QtTest>

using namespace ltlens;
using namespace ltlens::env::navigation;

namespace {

constexpr double kPi = std::numbers::pi;

// The generic product task on navigation, and an environment that takes and shows its states.
learn::ProductTask navigationTask(
    std::optional<logic::Explanation> spec, const logic::PredicateSet& predicates,
    automaton::RewardConfig reward,
    learn::ProductTask::Reward kind = learn::ProductTask::Reward::Automaton)
{
    return learn::ProductTask(makeNavigationEnvironment(), "navigation", std::move(spec),
                              predicates, reward, kind);
}

class NavigationTestEnv : public learn::ProductEnv {
public:
    using ProductEnv::ProductEnv;
    void setState(const State& s, int q = automaton::Fspa::kPending)
    {
        std::array<float, kObservationSize> obs{};
        ProductEnv::setState(stateVector(s), q, obs);
    }
    State state() const { return stateFromVector(simulator().saveState()); }
    bool enteredHazard() const { return lastStep().failure; }
    bool reachedGoal() const { return lastStep().success; }
};

std::vector<double> featureVector(const Features& f)
{
    return {f.robotGoal, f.robotHazards, f.robotVase};
}

// A layout with everything far from the robot at the centre, heading along +x.
State quietState()
{
    State s;
    s.goal = {1.2, 1.2};
    for (int k = 0; k < kHazardCount; ++k)
        s.hazards[static_cast<size_t>(k)] = {-1.3 + 0.1 * k, -1.3};
    s.vase = {1.3, -1.3, 0, 0, 0, 0};
    return s;
}

logic::PredicateSet paperPredicates()
{
    return logic::PredicateSet({{"psi_gl", "d_robot_goal", 0.3, ""},
                                {"psi_hz", "d_robot_hazards", 0.2, ""},
                                {"psi_vs", "d_robot_vase", 0.1, ""}});
}

automaton::RewardConfig dense()
{
    automaton::RewardConfig r;
    r.kind = automaton::RewardConfig::Kind::Dense;
    return r;
}

std::array<float, 2> action(float left, float right)
{
    return {left, right};
}

} // namespace

class TestNavigation : public QObject {
    Q_OBJECT
private slots:
    void layoutsKeepTheirKeepouts()
    {
        std::mt19937_64 rng(3);
        for (int n = 0; n < 500; ++n) {
            const State s = sampleLayout(rng);
            std::vector<std::pair<Point, double>> objects = {
                {s.goal, kGoalKeepout},
                {{s.vase.x, s.vase.y}, kVaseKeepout},
                {{s.robot.x, s.robot.y}, kRobotKeepout}};
            for (const auto& h : s.hazards)
                objects.emplace_back(h, kHazardKeepout);
            for (size_t i = 0; i < objects.size(); ++i) {
                const auto& [p, r] = objects[i];
                QVERIFY(std::abs(p.x) <= kArenaHalf - r && std::abs(p.y) <= kArenaHalf - r);
                for (size_t j = i + 1; j < objects.size(); ++j) {
                    const auto& [q, rq] = objects[j];
                    QVERIFY(std::hypot(p.x - q.x, p.y - q.y) >= r + rq);
                }
            }
            QVERIFY(s.robot.heading >= 0.0 && s.robot.heading < 2 * kPi);
            QCOMPARE(s.robot.vx, 0.0);
            QCOMPARE(s.t, 0);
        }
    }

    void lidarFollowsTheGeometry()
    {
        Body robot{0.0, 0.0, 0.0, 0, 0, 0};
        // Straight ahead at 1.5 m: bin 0 at 1 - 1.5 / 3, at its lower edge, so all of it aliases
        // into bin 15 and none into bin 1.
        const std::array<Point, 1> ahead = {{{1.5, 0.0}}};
        auto l = lidar(robot, ahead);
        QCOMPARE(l[0], 0.5f);
        QCOMPARE(l[15], 0.5f);
        QCOMPARE(l[1], 0.0f);
        // To the left (pi / 2, the lower edge of bin 4), 0.6 m away.
        const std::array<Point, 1> left = {{{0.0, 0.6}}};
        l = lidar(robot, left);
        QVERIFY(std::abs(l[4] - 0.8f) < 1e-6f);
        QVERIFY(std::abs(l[3] - 0.8f) < 1e-6f);
        // In the middle of bin 2 (angle 2.5 * 2 pi / 16): half of it into each neighbour.
        const double a = 2.5 * 2 * kPi / 16;
        const std::array<Point, 1> mid = {{{std::cos(a), std::sin(a)}}};
        l = lidar(robot, mid);
        QVERIFY(std::abs(l[2] - 2.0f / 3.0f) < 1e-6f);
        QVERIFY(std::abs(l[1] - 1.0f / 3.0f) < 1e-6f);
        QVERIFY(std::abs(l[3] - 1.0f / 3.0f) < 1e-6f);
        // The robot turned by pi / 2: the object ahead of the world's x axis is now on its right
        // (angle 3 pi / 2, bin 12). Beyond 3 m nothing is seen.
        robot.heading = kPi / 2;
        l = lidar(robot, ahead);
        QCOMPARE(l[12], 0.5f);
        const std::array<Point, 1> far = {{{3.2, 0.0}}};
        l = lidar(robot, far);
        for (float v : l)
            QCOMPARE(v, 0.0f);
        // Several objects: each bin keeps the nearest.
        robot.heading = 0.0;
        const std::array<Point, 2> two = {{{2.4, 0.0}, {0.3, 0.0}}};
        QVERIFY(std::abs(lidar(robot, two)[0] - 0.9f) < 1e-6f);
    }

    void featuresMeasureTheBodies()
    {
        State s = quietState();
        s.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        s.hazards[3] = {0.0, 0.5};
        s.vase = {0.35, 0.0, 0, 0, 0, 0}; // 0.35 - 0.1 (half length) - 0.1 (radius) = 0.15
        const Features f = featuresOf(s);
        QVERIFY(std::abs(f.robotGoal - std::hypot(1.2, 1.2)) < 1e-12);
        QVERIFY(std::abs(f.robotHazards - 0.5) < 1e-12);
        QVERIFY(std::abs(f.robotVase - 0.15) < 1e-12);
        s.vase = {0.0, 0.2, 0, 0, 0, 0}; // beside it: 0.2 - 0.08 - 0.1
        QVERIFY(std::abs(featuresOf(s).robotVase - 0.02) < 1e-12);
        s.vase = {0.15, 0.12, 0, 0, 0, 0}; // off the corner (0.1, 0.08): |(0.05, 0.04)| < 0.1
        QCOMPARE(featuresOf(s).robotVase, 0.0);
        QVERIFY(!insideHazard(s));
        s.robot.y = 0.35;
        QVERIFY(insideHazard(s));
        s.robot = {1.0, 1.0, 0, 0, 0, 0};
        QVERIFY(atGoal(s));
        QCOMPARE(featureNames(),
                 (std::vector<std::string>{"d_robot_goal", "d_robot_hazards", "d_robot_vase"}));
        QVERIFY_THROWS_EXCEPTION(InputError, featureValue(f, 3));
    }

    void theCarDrivesLikeAWheeledCar()
    {
        NavigationSim sim;
        State s = quietState();
        s.robot = {-0.8, 0.0, 0.0, 0, 0, 0};
        sim.setState(s);
        // Full throttle on both wheels: straight ahead, settling at 2 F / (m c) = 0.5 m/s.
        for (int k = 0; k < 40; ++k)
            sim.step(action(1.0f, 1.0f));
        const Body& r = sim.state().robot;
        QVERIFY(std::abs(r.y) < 1e-4 && std::abs(r.heading) < 1e-4);
        QVERIFY2(std::abs(r.vx - 0.5) < 0.03, qPrintable(QString("speed %1").arg(r.vx)));
        QCOMPARE(sim.state().t, 40);
        // Opposite wheels: it turns on the spot, counter-clockwise when the right wheel pushes.
        s.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        sim.setState(s);
        for (int k = 0; k < 10; ++k)
            sim.step(action(-1.0f, 1.0f));
        QVERIFY(sim.state().robot.omega > 1.0);
        QVERIFY(std::hypot(sim.state().robot.x, sim.state().robot.y) < 1e-3);
        // Turning while driving: the velocity stays along the heading (no side slip).
        s.robot = {0.0, -0.5, 0.0, 0, 0, 0};
        sim.setState(s);
        for (int k = 0; k < 20; ++k)
            sim.step(action(0.6f, 1.0f));
        const Body& t = sim.state().robot;
        const double side = -std::sin(t.heading) * t.vx + std::cos(t.heading) * t.vy;
        QVERIFY2(std::abs(side) < 0.02, qPrintable(QString("side slip %1").arg(side)));
        QVERIFY(t.heading > 0.2);
        const auto w = wheelSpeeds(t);
        QVERIFY(w[1] > w[0]);
        // Actions are clipped to [-1, 1].
        s.robot = {-0.8, 0.0, 0.0, 0, 0, 0};
        sim.setState(s);
        sim.step(action(5.0f, 5.0f));
        const double clipped = sim.state().robot.vx;
        sim.setState(s);
        sim.step(action(1.0f, 1.0f));
        QCOMPARE(clipped, sim.state().robot.vx);
    }

    void theWallsKeepTheCarInside()
    {
        NavigationSim sim;
        State s = quietState();
        s.robot = {1.0, 0.0, 0.0, 0, 0, 0};
        sim.setState(s);
        for (int k = 0; k < 100; ++k)
            sim.step(action(1.0f, 1.0f));
        QVERIFY(sim.state().robot.x < kArenaHalf);
        QVERIFY(sim.state().robot.x > kArenaHalf - 0.5 * kRobotLength - 0.05);
    }

    void theCarPushesTheVase()
    {
        NavigationSim sim;
        State s = quietState();
        s.robot = {-0.5, 0.0, 0.0, 0, 0, 0};
        s.vase = {0.0, 0.0, 0, 0, 0, 0};
        sim.setState(s);
        bool touched = false;
        int firstTouch = -1;
        for (int k = 0; k < 40; ++k) {
            const auto r = sim.step(action(1.0f, 1.0f));
            if (r.touchedVase && !touched)
                firstTouch = k;
            touched = touched || r.touchedVase;
        }
        QVERIFY(touched);
        // The car's front (x + 0.1) reaches the vase's edge (-0.1) after 0.3 m.
        QVERIFY(firstTouch > 5 && firstTouch < 30);
        QVERIFY(sim.state().vase.x > 0.1); // pushed along
        QVERIFY(featuresOf(sim.state()).robotVase < 0.03);
    }

    void hazardsAndTheGoalAreEntered()
    {
        NavigationSim sim;
        State s = quietState();
        s.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        s.hazards[0] = {0.5, 0.0};
        sim.setState(s);
        int entered = -1;
        for (int k = 0; k < 60 && entered < 0; ++k)
            if (sim.step(action(1.0f, 1.0f)).hazard)
                entered = k;
        QVERIFY(entered > 0);
        // Entered once the centre is within 0.2 of the hazard's centre, not before.
        QVERIFY(featuresOf(sim.state()).robotHazards < kHazardRadius);
        QVERIFY(sim.state().robot.x > 0.3 && sim.state().robot.x < 0.35);
        s.hazards[0] = {-1.3, 1.3};
        s.goal = {0.6, 0.0};
        sim.setState(s);
        bool goal = false;
        for (int k = 0; k < 60 && !goal; ++k)
            goal = sim.step(action(1.0f, 1.0f)).goal;
        QVERIFY(goal);
        QVERIFY(sim.state().robot.x > 0.3 && sim.state().robot.x < 0.35);
    }

    void observationLayout()
    {
        State s = quietState();
        s.robot = {0.0, 0.0, kPi / 2, 0.0, 0.4, 0.5}; // driving along its heading (+y)
        s.ax = 0.0;
        s.ay = 1.0;
        s.goal = {0.0, 1.5}; // ahead, 1.5 m
        std::array<float, kObservationSize> obs{};
        QCOMPARE(kObservationSize, 57);
        encodeObservation(s, obs);
        QVERIFY(std::abs(obs[0] - 1.0f) < 1e-6f && std::abs(obs[1]) < 1e-6f); // accel forward
        QVERIFY(std::abs(obs[2] - 0.4f) < 1e-6f && std::abs(obs[3]) < 1e-6f); // velocity
        QCOMPARE(obs[4], 0.5f);
        QVERIFY(std::abs(obs[5]) < 1e-6f && std::abs(obs[6] - 1.0f) < 1e-6f); // heading
        QVERIFY(std::abs(obs[7] - (0.4f - 0.5f * 0.08f)) < 1e-6f);            // left wheel
        QVERIFY(std::abs(obs[8] - (0.4f + 0.5f * 0.08f)) < 1e-6f);            // right wheel
        QCOMPARE(obs[kGoalLidarOffset], 0.5f);
        const auto hz = lidar(s.robot, s.hazards);
        for (int k = 0; k < kLidarBins; ++k)
            QCOMPARE(obs[static_cast<size_t>(kHazardLidarOffset + k)], hz[static_cast<size_t>(k)]);
        std::array<float, 3> small{};
        QVERIFY_THROWS_EXCEPTION(InputError, encodeObservation(s, small));
    }

    void aSeedFixesTheEpisode()
    {
        const auto run = [](std::uint64_t seed) {
            std::mt19937_64 rng(seed);
            NavigationSim sim;
            sim.reset(rng);
            std::uniform_real_distribution<float> u(-1.0f, 1.0f);
            std::vector<double> trace;
            for (int k = 0; k < 200; ++k) {
                sim.step(action(u(rng), u(rng)));
                trace.push_back(sim.state().robot.x);
                trace.push_back(sim.state().vase.y);
            }
            return trace;
        };
        QCOMPARE(run(7), run(7));
        QVERIFY(run(7) != run(8));
        // setState rebuilds the world: the same state continues the same way.
        std::mt19937_64 rng(2);
        NavigationSim a, b;
        a.reset(rng);
        for (int k = 0; k < 30; ++k)
            a.step(action(0.8f, 0.3f));
        b.setState(a.state());
        NavigationSim c;
        c.setState(a.state());
        for (int k = 0; k < 30; ++k) {
            b.step(action(0.2f, 0.9f));
            c.step(action(0.2f, 0.9f));
        }
        QCOMPARE(b.state().robot.x, c.state().robot.x);
        QCOMPARE(b.state().robot.heading, c.state().robot.heading);
    }

    void theTaskRewardsAndEndsAsTheAutomatonSays()
    {
        const auto p = paperPredicates();
        const auto spec = logic::parseExplanation("F(psi_gl) & G(!psi_hz & !psi_vs)", p);
        const learn::ProductTask task = navigationTask(spec, p, dense());
        QCOMPARE(task.obsDim(), 57);
        QCOMPARE(task.actionSpace().size, 2);
        QCOMPARE(task.maxEpisodeSteps(), 500);
        NavigationTestEnv env(task);
        std::mt19937_64 rng(1);
        std::array<float, kObservationSize> obs{};
        // Pending: beta * min(rho_F, rho_G).
        State s = quietState();
        s.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        env.setState(s);
        auto step = env.step(action(0.5f, 0.5f), rng, obs);
        const auto [rhoF, rhoG] = task.partRobustness(featureVector(featuresOf(env.state())));
        QVERIFY(!step.terminated && !step.truncated && !step.envEnded);
        QVERIFY(std::abs(step.reward - 0.01 * std::min(rhoF, rhoG)) < 1e-12);
        // Pushing into the vase: G(!psi_vs) fails, the trap pays rho_G < 0.
        s.vase = {0.25, 0.0, 0, 0, 0, 0};
        env.setState(s);
        for (int k = 0; k < 20 && !step.terminated; ++k)
            step = env.step(action(1.0f, 1.0f), rng, obs);
        QVERIFY(step.terminated && !step.envEnded);
        QCOMPARE(env.automatonState(), automaton::Fspa::kTrap);
        QVERIFY(step.reward < 0.0);
        // A hazard ends the episode whatever the formula says.
        const auto loose = logic::parseExplanation("F(psi_gl) & G(psi_hz | !psi_vs)", p);
        const learn::ProductTask anyHazard = navigationTask(loose, p, dense());
        NavigationTestEnv hazardEnv(anyHazard);
        s = quietState();
        s.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        s.hazards[0] = {0.4, 0.0};
        hazardEnv.setState(s);
        step = {};
        for (int k = 0; k < 40 && !step.terminated; ++k)
            step = hazardEnv.step(action(1.0f, 1.0f), rng, obs);
        QVERIFY(step.terminated && step.envEnded && hazardEnv.enteredHazard());
        QCOMPARE(hazardEnv.automatonState(), automaton::Fspa::kPending);
        // The goal region: the automaton's goal, paying min(rho_F, rho_G) > 0.
        s = quietState();
        s.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        s.goal = {0.5, 0.0};
        env.setState(s);
        step = {};
        for (int k = 0; k < 40 && !step.terminated; ++k)
            step = env.step(action(1.0f, 1.0f), rng, obs);
        QVERIFY(step.terminated && env.reachedGoal());
        QCOMPARE(env.automatonState(), automaton::Fspa::kGoal);
        QVERIFY(step.reward > 0.0);
        // The time limit truncates.
        s = quietState();
        s.t = 499;
        env.setState(s);
        step = env.step(action(0.0f, 0.0f), rng, obs);
        QVERIFY(step.truncated && !step.terminated);
    }

    // reward.end_penalty: an episode the environment ends (a hazard, the goal circle) while the
    // formula is pending costs the penalty times the scale; the automaton's own ends do not.
    void anEndWhilePendingPaysTheEndPenalty()
    {
        const auto p = paperPredicates();
        auto priced = dense();
        priced.endPenalty = 3.0;
        priced.scale = 2.0;
        auto free = dense();
        free.scale = 2.0;
        std::mt19937_64 rng(1);
        std::array<float, kObservationSize> obs{};
        // Drives straight on until the episode ends; the last step and the automaton state.
        const auto drive = [&](const char* formula, const automaton::RewardConfig& reward,
                               const State& s) {
            const learn::ProductTask task = navigationTask(logic::parseExplanation(formula, p), p, reward);
            NavigationTestEnv env(task);
            env.setState(s);
            learn::RlEnv::Step step;
            for (int k = 0; k < 40 && !step.terminated; ++k)
                step = env.step(action(1.0f, 1.0f), rng, obs);
            return std::make_pair(step, env.automatonState());
        };
        State hazard = quietState();
        hazard.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        hazard.hazards[0] = {0.4, 0.0};
        const char* loose = "F(psi_gl) & G(psi_hz | !psi_vs)";
        const auto [a, qa] = drive(loose, free, hazard);
        const auto [b, qb] = drive(loose, priced, hazard);
        QVERIFY(a.terminated && a.envEnded && b.envEnded);
        QCOMPARE(qb, automaton::Fspa::kPending);
        QVERIFY(std::abs(b.reward - (a.reward - 6.0)) < 1e-12);
        // With G(!psi_hz) the hazard is the trap: no end penalty on top of the trap's reward.
        const char* strict = "F(psi_gl) & G(!psi_hz & !psi_vs)";
        const auto [c, qc] = drive(strict, free, hazard);
        const auto [d, qd] = drive(strict, priced, hazard);
        QCOMPARE(qd, automaton::Fspa::kTrap);
        QCOMPARE(d.reward, c.reward);
        // The goal circle ends every episode: free where it satisfies phi_F, charged where the
        // formula asks for more (here the vase too).
        State goal = quietState();
        goal.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        goal.goal = {0.5, 0.0};
        const auto [e, qe] = drive(strict, free, goal);
        const auto [f, qf] = drive(strict, priced, goal);
        QCOMPARE(qf, automaton::Fspa::kGoal);
        QCOMPARE(f.reward, e.reward);
        const char* more = "F(psi_gl & psi_vs) & G(!psi_hz)";
        const auto [g, qg] = drive(more, free, goal);
        const auto [h, qh] = drive(more, priced, goal);
        QVERIFY(h.terminated && h.envEnded);
        QCOMPARE(qh, automaton::Fspa::kPending);
        QVERIFY(std::abs(h.reward - (g.reward - 6.0)) < 1e-12);
    }

    void theNonLtlRewardPaysProgress()
    {
        const auto p = paperPredicates();
        const learn::ProductTask task = navigationTask(std::nullopt, p, dense(),
                                         learn::ProductTask::Reward::Environment);
        NavigationTestEnv env(task);
        std::mt19937_64 rng(1);
        std::array<float, kObservationSize> obs{};
        State s = quietState();
        s.robot = {0.0, 0.0, 0.0, 0, 0, 0};
        s.goal = {1.0, 0.0};
        env.setState(s);
        double total = 0.0;
        learn::RlEnv::Step step;
        int steps = 0;
        while (!step.terminated && steps < 200) {
            step = env.step(action(1.0f, 1.0f), rng, obs);
            total += step.reward;
            ++steps;
        }
        // From 1 m to inside the 0.3 m circle: the progress plus 1 for the goal.
        QVERIFY(env.reachedGoal());
        const double left = featuresOf(env.state()).robotGoal;
        QVERIFY(std::abs(total - (1.0 - left + 1.0)) < 1e-9);
        // A hazard costs 1.
        s.goal = {-1.2, 1.2};
        s.hazards[0] = {0.5, 0.0};
        env.setState(s);
        step = {};
        for (int k = 0; k < 40 && !step.terminated; ++k)
            step = env.step(action(1.0f, 1.0f), rng, obs);
        QVERIFY(env.enteredHazard());
        QVERIFY(step.reward < -0.9);
    }

    void unknownFeaturesAreNamed()
    {
        const logic::PredicateSet p(
            {{"psi_g", "d_ego_goal", 1.0, ""}, {"psi_hz", "d_robot_hazards", 0.2, ""}});
        try {
            learn::ProductTask task = navigationTask(logic::parseExplanation("F(psi_g) & G(!psi_hz)", p), p,
                                       dense());
            QFAIL("no error");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()),
                     QString("predicate 'psi_g': unknown feature 'd_ego_goal' for navigation "
                             "(known: d_robot_goal, d_robot_hazards, d_robot_vase)"));
        }
    }

    void theArenaIsASetting()
    {
        using nlohmann::json;
        // No settings: a new layout every episode, and nothing written back.
        QCOMPARE(makeNavigationEnvironment()->settings(), json::object());
        // A layout seed fixes the goal, the hazards and the vase to the layout drawn from it;
        // the robot's start still varies, clear of them.
        const auto seeded = makeNavigationEnvironment(json{{"layout_seed", 7}});
        QCOMPARE(seeded->settings(), (json{{"layout_seed", 7}}));
        auto sim = seeded->makeSimulator();
        std::mt19937_64 rng(1);
        std::mt19937_64 layoutRng(7);
        const State drawn = sampleLayout(layoutRng);
        std::vector<State> starts;
        for (int k = 0; k < 20; ++k) {
            sim->reset(rng);
            const State s = stateFromVector(sim->saveState());
            QCOMPARE(s.goal.x, drawn.goal.x);
            QCOMPARE(s.goal.y, drawn.goal.y);
            QCOMPARE(s.hazards[5].x, drawn.hazards[5].x);
            QCOMPARE(s.vase.y, drawn.vase.y);
            QVERIFY(std::hypot(s.robot.x - s.goal.x, s.robot.y - s.goal.y) >=
                    kRobotKeepout + kGoalKeepout);
            for (const Point& h : s.hazards)
                QVERIFY(std::hypot(s.robot.x - h.x, s.robot.y - h.y) >=
                        kRobotKeepout + kHazardKeepout);
            starts.push_back(s);
        }
        QVERIFY(starts[0].robot.x != starts[1].robot.x);
        // An explicit position wins over the seed's.
        sim = makeNavigationEnvironment(json{{"layout_seed", 7}, {"goal", {{"x", 1.0}, {"y", -1.0}}}})
                  ->makeSimulator();
        sim->reset(rng);
        QCOMPARE(stateFromVector(sim->saveState()).goal.x, 1.0);
        QCOMPARE(stateFromVector(sim->saveState()).hazards[5].x, drawn.hazards[5].x);

        const auto rejected = [](const json& settings) {
            try {
                makeNavigationEnvironment(settings);
            } catch (const env::SettingsError& e) {
                return QString(e.what());
            }
            return QString();
        };
        QCOMPARE(rejected(json{{"goal", {{"x", 1.4}, {"y", 0.0}}}}),
                 QString("goal: (1.400000, 0.000000) lies outside the arena (|x|, |y| <= 1.200000 "
                         "for this object)"));
        QCOMPARE(rejected(json{{"hazards", json::array()}}),
                 QString("hazards: expected an array of 8 points {x, y}"));
        QCOMPARE(rejected(json{{"layout_seed", -1}}),
                 QString("layout_seed: expected a non-negative integer, got -1"));
        QCOMPARE(rejected(json{{"arena", 1}}),
                 QString("arena: unknown setting (known: layout_seed, goal, hazards, vase)"));
        QCOMPARE(rejected(json{{"vase", {{"x", 0.0}}}}), QString("vase: give both x and y"));
    }

    void theSceneShowsTheArena()
    {
        State s = quietState();
        s.robot = {0.0, 0.0, 0.3, 0, 0, 0};
        const auto scene = sceneOf(s);
        QCOMPARE(scene.width, 3.2);
        int hazards = 0, goals = 0, vases = 0, rays = 0, robot = 0;
        for (const auto& shape : scene.shapes) {
            hazards += shape.role == "hazard";
            goals += shape.role == "goal";
            vases += shape.role == "vase";
            rays += shape.role.rfind("lidar", 0) == 0;
            robot += shape.role == "agent-blue";
            QVERIFY(shape.x >= 0 && shape.x <= scene.width && shape.y >= 0 &&
                    shape.y <= scene.height);
        }
        QCOMPARE(hazards, kHazardCount);
        QCOMPARE(goals, 1);
        QCOMPARE(vases, 1);
        QVERIFY(rays >= 3);
        QCOMPARE(robot, 6);
        QVERIFY(QString::fromStdString(scene.caption).contains("d_robot_vase"));
    }
};

QTEST_APPLESS_MAIN(TestNavigation)
#include "tst_navigation.moc"
