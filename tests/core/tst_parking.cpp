// Parking on Box2D: the bicycle model against its equations, contacts, the observation layout,
// the reset distribution, determinism, the lot's settings, and the product task's rewards and
// endings.
#include "env/parking/parking.h"
#include "env/parking/parking_environment.h"
#include "env/parking/parking_settings.h"
#include "env/parking/parking_sim.h"
#include "learn/rl/product_task.h"
#include "logic/parser.h"
#include "util/errors.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <vector>

#include <QtTest>

using namespace ltlens;
using namespace ltlens::env::parking;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 1.0 / 15.0;

// The generic product task on parking, and an environment that takes and shows parking states.
learn::ProductTask parkingTask(std::optional<logic::Explanation> spec,
                               const logic::PredicateSet& predicates,
                               automaton::RewardConfig reward)
{
    return learn::ProductTask(makeParkingEnvironment(), "parking", std::move(spec), predicates,
                              reward);
}

class ParkingTestEnv : public learn::ProductEnv {
public:
    using ProductEnv::ProductEnv;
    void setState(const State& s, int q = automaton::Fspa::kPending)
    {
        std::array<float, kObservationSize> obs{};
        ProductEnv::setState(stateVector(s), q, obs);
    }
    State state() const { return stateFromVector(simulator().saveState()); }
    bool crashed() const { return lastStep().failure; }
};

std::vector<double> featureVector(const State& s)
{
    const Features f = featuresOf(s);
    return {f.egoGoal, f.egoOther, f.egoWall, f.egoOtherGap};
}

logic::PredicateSet paperPredicates()
{
    return logic::PredicateSet({{"psi_g", "d_ego_goal", 1.0, ""},
                                {"psi_o", "d_ego_other", 3.0, ""},
                                {"psi_w", "d_ego_wall", 4.0, ""}});
}

logic::Explanation paperSpec(const logic::PredicateSet& p)
{
    return logic::parseExplanation("F(psi_g) & G(!psi_o & !psi_w)", p);
}

automaton::RewardConfig dense()
{
    automaton::RewardConfig r;
    r.kind = automaton::RewardConfig::Kind::Dense;
    return r;
}

// A state far from everything: the other car parked in a corner, away from the ego car.
State quietState()
{
    State s;
    s.other = {-28.0, -4.0, 0.0, 0.0};
    s.goal = 3;
    return s;
}

} // namespace

class TestParking : public QObject {
    Q_OBJECT
private slots:
    void spotsFollowTheReferenceLayout()
    {
        for (int k = 0; k < kSpotCount; ++k) {
            const Spot p = spot(k);
            QCOMPARE(p.x, (k % 14 - 6) * 4.0 - 2.0);
            QCOMPARE(p.y, k < 14 ? 14.0 : -14.0);
            QCOMPARE(p.heading, k < 14 ? kPi / 2 : -kPi / 2);
        }
        QCOMPARE(spot(0).x, -26.0);
        QCOMPARE(spot(13).x, 26.0);
        QVERIFY_THROWS_EXCEPTION(InputError, spot(28));
        QVERIFY_THROWS_EXCEPTION(InputError, spot(-1));
    }

    void bicycleModelFollowsItsEquations()
    {
        // Straight: only x moves, then the speed grows.
        const Vehicle straight = bicycleStep({1.0, 2.0, 0.0, 10.0}, 3.0, 0.0, kDt);
        QCOMPARE(straight.x, 1.0 + 10.0 * kDt);
        QCOMPARE(straight.y, 2.0);
        QCOMPARE(straight.heading, 0.0);
        QCOMPARE(straight.speed, 10.0 + 3.0 * kDt);
        // Full left steer at heading 0.3: slip angle atan(tan(pi/4) / 2) = atan(0.5).
        const double beta = std::atan(0.5);
        const Vehicle turn = bicycleStep({0.0, 0.0, 0.3, 8.0}, -2.0, kPi / 4, kDt);
        QVERIFY(std::abs(turn.x - 8.0 * std::cos(0.3 + beta) * kDt) < 1e-12);
        QVERIFY(std::abs(turn.y - 8.0 * std::sin(0.3 + beta) * kDt) < 1e-12);
        QVERIFY(std::abs(turn.heading - (0.3 + 8.0 * std::sin(beta) / 2.5 * kDt)) < 1e-12);
        QVERIFY(std::abs(turn.speed - (8.0 - 2.0 * kDt)) < 1e-12);
        // Reversing with right steer turns the other way.
        const Vehicle back = bicycleStep({0.0, 0.0, 0.0, -4.0}, 0.0, -kPi / 4, kDt);
        QVERIFY(back.x < 0.0 && back.heading > 0.0);
        QVERIFY(std::abs(back.heading - (-4.0 * std::sin(-beta) / 2.5 * kDt)) < 1e-12);
        // Above the speed limit the acceleration is at most (limit - speed).
        QVERIFY(std::abs(bicycleStep({0, 0, 0, 45.0}, 5.0, 0.0, kDt).speed - (45.0 - 5.0 * kDt)) <
                1e-12);
        QVERIFY(std::abs(bicycleStep({0, 0, 0, -42.0}, -5.0, 0.0, kDt).speed -
                         (-42.0 + 2.0 * kDt)) < 1e-12);
        QCOMPARE(bicycleStep({0, 0, 0, 39.0}, 5.0, 0.0, kDt).speed, 39.0 + 5.0 * kDt);
    }

    void featuresAreTrueDistances()
    {
        State s = quietState();
        s.ego = {10.0, 2.0, 0.0, 0.0};
        s.other = {13.0, 6.0, kPi, 2.0};
        s.goal = 0; // (-26, 14)
        const Features f = featuresOf(s);
        QCOMPARE(f.egoOther, 5.0); // not |2 ego - other| as the reference code had it
        // The gap between the bodies: y from 3 (ego's side) to 5 (the other's).
        QVERIFY(std::abs(f.egoOtherGap - 2.0) < 1e-12);
        QCOMPARE(f.egoGoal, std::hypot(36.0, 12.0));
        QCOMPARE(f.egoWall, 19.0); // y = 2 is 19 from the wall line at y = 21
        s.ego = {30.0, -18.0, 0.0, 0.0};
        QCOMPARE(featuresOf(s).egoWall, 3.0);
        QCOMPARE(featureNames(), (std::vector<std::string>{"d_ego_goal", "d_ego_other",
                                                           "d_ego_wall", "d_ego_other_gap"}));
    }

    void carGapIsTheDistanceBetweenTheBodies()
    {
        const Vehicle ego{0.0, 0.0, 0.0, 0.0};
        const auto near = [](double a, double b) { return std::abs(a - b) < 1e-9; };
        QVERIFY(near(carGap(ego, {7.0, 0.0, 0.0, 0.0}), 2.0));                  // end to end
        QVERIFY(near(carGap(ego, {0.0, 5.0, kPi / 2, 0.0}), 1.5));              // a T, turned
        QVERIFY(near(carGap(ego, {8.0, 4.0, kPi, 0.0}), std::hypot(3.0, 2.0))); // corners
        QCOMPARE(carGap(ego, {3.0, 0.5, 0.3, 0.0}), 0.0);                       // overlapping
        QCOMPARE(carGap(ego, {0.0, 0.0, 1.0, 0.0}), 0.0); // one over the other
        // Any poses: against the closest pair of points sampled along both outlines, and zero
        // exactly when Box2D reports a contact.
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> pos(-8.0, 8.0), turn(-kPi, kPi);
        const auto outline = [](const Vehicle& v) {
            std::vector<std::array<double, 2>> pts;
            const double c = std::cos(v.heading), sn = std::sin(v.heading);
            for (int k = 0; k <= 200; ++k) {
                const double t = k / 200.0;
                const std::array<std::array<double, 2>, 4> local = {{{-2.5 + 5 * t, 1.0},
                                                                     {-2.5 + 5 * t, -1.0},
                                                                     {-2.5, -1 + 2 * t},
                                                                     {2.5, -1 + 2 * t}}};
                for (const auto& l : local)
                    pts.push_back({v.x + l[0] * c - l[1] * sn, v.y + l[0] * sn + l[1] * c});
            }
            return pts;
        };
        ParkingSim sim;
        State s = quietState();
        s.ego = ego;
        int apart = 0, touching = 0;
        for (int k = 0; k < 300; ++k) {
            const Vehicle other{pos(rng), pos(rng), turn(rng), 0.0};
            s.other = other;
            const double g = carGap(ego, other);
            const bool contact = sim.contacts(s).egoOther;
            if (g == 0.0) {
                QVERIFY(contact);
                ++touching;
                continue;
            }
            ++apart;
            // Box2D gives polygons a 1 cm skin: a gap under 2 cm counts as touching there.
            if (g > 0.025 || g < 0.005)
                QVERIFY2(contact == (g < 0.005), qPrintable(QString("gap %1").arg(g)));
            double sampled = 1e9;
            const auto a = outline(ego), b = outline(other);
            for (const auto& p : a)
                for (const auto& q : b)
                    sampled = std::min(sampled, std::hypot(p[0] - q[0], p[1] - q[1]));
            QVERIFY2(g <= sampled + 1e-9 && sampled - g < 0.02,
                     qPrintable(QString("gap %1, sampled %2").arg(g).arg(sampled)));
        }
        QVERIFY(apart > 50 && touching > 50);
    }

    void observationLayout()
    {
        State s;
        s.ego = {2.0, -3.0, kPi / 2, 5.0}; // vy = 5
        s.other = {-4.0, 1.0, kPi, 10.0};  // vx = -10
        s.goal = 14;                       // (-26, -14), heading -pi/2
        std::array<float, kObservationSize> o{};
        encodeObservation(s, 0, o);
        const auto near = [&](int i, double v) {
            if (std::abs(o[static_cast<size_t>(i)] - v) > 1e-6)
                QFAIL(qPrintable(
                    QString("obs[%1] = %2, expected %3").arg(i).arg(o[size_t(i)]).arg(v)));
        };
        near(0, -6.0);                // other x - ego x
        near(1, 4.0);                 // other y - ego y
        near(2, (-10.0 - 0.0) / 5.0); // relative vx / 5
        near(3, (0.0 - 5.0) / 5.0);   // relative vy / 5
        near(4, -1.0);                // cos of the other's (absolute) heading
        near(5, 0.0);
        near(6, 2.0);
        near(7, -3.0);
        near(8, 0.0);
        near(9, 1.0);
        near(10, 0.0);
        near(11, 1.0);
        near(12, -26.0);
        near(13, -14.0);
        near(14, 0.0);
        near(15, 0.0);
        near(16, 0.0);
        near(17, -1.0);
        near(18, 0.0);
        std::array<float, 18> small{};
        QVERIFY_THROWS_EXCEPTION(InputError, encodeObservation(s, 0, small));
    }

    void box2dContactsFindWallsAndTheOtherCar()
    {
        ParkingSim sim;
        State s = quietState();
        // The inner face of the wall at x = 35 is at 34.5; the car is 5 m long and 2 m wide.
        s.ego = {31.9, 0.0, 0.0, 0.0};
        QVERIFY(!sim.contacts(s).egoWall);
        s.ego = {32.1, 0.0, 0.0, 0.0};
        QVERIFY(sim.contacts(s).egoWall);
        s.ego = {33.3, 0.0, kPi / 2, 0.0}; // turned: only 1 m to either side
        QVERIFY(!sim.contacts(s).egoWall);
        s.ego = {33.6, 0.0, kPi / 2, 0.0};
        QVERIFY(sim.contacts(s).egoWall);
        s.ego = {0.0, -19.4, 0.0, 0.0}; // the bottom wall's inner face is at -20.5
        QVERIFY(!sim.contacts(s).egoWall);
        s.ego = {0.0, -19.6, 0.0, 0.0};
        QVERIFY(sim.contacts(s).egoWall);
        // Two cars end to end, then side by side.
        s.ego = {0.0, 0.0, 0.0, 0.0};
        s.other = {5.1, 0.0, 0.0, 0.0};
        QVERIFY(!sim.contacts(s).egoOther);
        s.other = {4.9, 0.0, 0.0, 0.0};
        QVERIFY(sim.contacts(s).egoOther);
        s.other = {0.0, 2.1, 0.0, 0.0};
        QVERIFY(!sim.contacts(s).egoOther);
        s.other = {0.0, 1.9, kPi, 0.0};
        QVERIFY(sim.contacts(s).egoOther);
        // Corner to corner at 45 degrees.
        s.other = {4.0, 2.5, kPi / 4, 0.0};
        QVERIFY(sim.contacts(s).egoOther);
        s.other = {-34.0, 0.0, 0.0, 0.0};
        QVERIFY(sim.contacts(s).otherWall);
    }

    void aStepHoldsTheActionForThreeFrames()
    {
        ParkingSim sim;
        std::mt19937_64 rng(3);
        State s = quietState();
        s.ego = {0.0, 0.0, 0.4, 2.0};
        const std::array<float, 2> action = {0.5f, -0.25f};
        const auto r = sim.step(s, action, rng);
        Vehicle v = s.ego;
        for (int k = 0; k < 3; ++k)
            v = bicycleStep(v, 2.5, -kPi / 16, kDt);
        QCOMPARE(r.next.ego.x, v.x);
        QCOMPARE(r.next.ego.y, v.y);
        QCOMPARE(r.next.ego.heading, v.heading);
        QCOMPARE(r.next.ego.speed, v.speed);
        QCOMPARE(r.next.t, 1);
        QVERIFY(!r.crashed());
        // Actions beyond [-1, 1] are clipped.
        std::mt19937_64 rng2(3);
        const std::array<float, 2> big = {7.0f, -9.0f};
        const std::array<float, 2> one = {1.0f, -1.0f};
        std::mt19937_64 rng3(3);
        QCOMPARE(sim.step(s, big, rng2).next.ego.x, sim.step(s, one, rng3).next.ego.x);
    }

    void drivingIntoAWallEndsAtTheFrameOfContact()
    {
        ParkingSim sim;
        std::mt19937_64 rng(1);
        State s = quietState();
        s.ego = {25.0, 0.0, 0.0, 10.0};
        const std::array<float, 2> coast = {0.0f, 0.0f};
        // The front reaches 34.5 when the centre is at 32: after 0.7 s, in frame 11 (step 4).
        for (int step = 1; step <= 3; ++step) {
            const auto r = sim.step(s, coast, rng);
            QVERIFY2(!r.crashed(), qPrintable(QString("step %1").arg(step)));
            s = r.next;
        }
        const auto r = sim.step(s, coast, rng);
        QVERIFY(r.hitWall && !r.hitOther);
        QVERIFY(std::abs(r.next.ego.x - (25.0 + 11 * 10.0 * kDt)) < 1e-9); // frame 11 of 12
    }

    void theOtherCarBrakesAfterHittingAWall()
    {
        ParkingSim sim;
        std::mt19937_64 rng(2);
        State s = quietState();
        s.other = {-31.0, 4.0, kPi, 6.0};
        const std::array<float, 2> stay = {0.0f, 0.0f};
        bool crashed = false;
        for (int k = 0; k < 60; ++k) {
            s = sim.step(s, stay, rng).next;
            crashed = crashed || s.otherCrashed;
        }
        QVERIFY(crashed);
        QVERIFY(std::abs(s.other.speed) < 0.5);
    }

    void resetDistribution()
    {
        ParkingSim sim;
        std::mt19937_64 rng(11);
        const int n = 4000;
        std::map<int, int> goals;
        std::map<std::pair<int, int>, int> starts;
        int lowerHalf = 0;
        for (int k = 0; k < n; ++k) {
            const State s = sim.reset(rng);
            QCOMPARE(s.ego.x, 0.0);
            QCOMPARE(s.ego.y, 0.0);
            QCOMPARE(s.ego.speed, 0.0);
            QVERIFY(s.ego.heading >= 0.0 && s.ego.heading < 2 * kPi);
            lowerHalf += s.ego.heading < kPi ? 1 : 0;
            ++goals[s.goal];
            QCOMPARE(s.other.speed, 5.0);
            QCOMPARE(s.other.heading, s.other.x < 0 ? 0.0 : kPi);
            ++starts[{int(s.other.x), int(s.other.y)}];
            QCOMPARE(s.t, 0);
            QVERIFY(!s.otherCrashed);
        }
        QCOMPARE(int(goals.size()), kSpotCount);
        for (const auto& [goal, count] : goals) // mean 143, sd about 12
            QVERIFY2(count > 95 && count < 195,
                     qPrintable(QString("spot %1: %2").arg(goal).arg(count)));
        QCOMPARE(int(starts.size()), 4);
        for (const auto& [start, count] : starts) // mean 1000, sd about 27
            QVERIFY2(count > 890 && count < 1110, qPrintable(QString::number(count)));
        QVERIFY(std::abs(lowerHalf - n / 2) < 140);
    }

    void aSeedFixesTheWholeEpisode()
    {
        const auto episode = [](std::uint64_t seed) {
            ParkingSim sim;
            std::mt19937_64 rng(seed);
            State s = sim.reset(rng);
            std::vector<double> trace;
            const std::array<float, 2> action = {0.3f, 0.6f};
            for (int k = 0; k < 40; ++k) {
                const auto r = sim.step(s, action, rng);
                s = r.next;
                trace.insert(trace.end(), {s.ego.x, s.ego.y, s.other.x, s.other.speed});
                if (r.crashed())
                    break;
            }
            return trace;
        };
        QCOMPARE(episode(5), episode(5));
        QVERIFY(episode(5) != episode(6));
    }

    // The defaults are the paper's lot, drawn as before: the heading, then the goal, then the
    // other car's start, and nothing for the fixed ego position.
    void theDefaultLotIsThePapers()
    {
        using nlohmann::json;
        const json settings = makeParkingEnvironment()->settings();
        QCOMPARE(settings, layoutJson(paperLayout()));
        QCOMPARE(settings.at("walls"), (json{{"x", 35.0}, {"y", 21.0}, {"thickness", 1.0}}));
        QCOMPARE(settings.at("spots"), (json{{"per_side", 14},
                                             {"first_x", -26.0},
                                             {"spacing", 4.0},
                                             {"width", 4.0},
                                             {"inner_y", 10.0},
                                             {"outer_y", 18.0}}));
        QVERIFY(settings.at("goal_spot").is_null());
        QCOMPARE(settings.at("start").at("x"), json::array({0.0, 0.0}));
        QCOMPARE(settings.at("start").at("heading"), json::array({0.0, 2 * kPi}));
        QCOMPARE(settings.at("other_car").at("starts").size(), size_t(4));
        QCOMPARE(settings.at("other_car").at("starts")[2],
                 (json{{"x", 30.0}, {"y", -4.0}, {"heading", kPi}}));
        QCOMPARE(settings.at("other_car").at("speed"), json(5.0));
        // Round trip, also through text (the run store keeps the dump).
        QCOMPARE(makeParkingEnvironment(settings)->settings(), settings);
        QCOMPARE(makeParkingEnvironment(json::parse(settings.dump()))->settings(), settings);
        QCOMPARE(makeParkingEnvironment(json{{"walls", json::object()}})->settings(), settings);

        const auto sim = makeParkingEnvironment(settings)->makeSimulator();
        std::mt19937_64 rng(9), paper(9);
        for (int k = 0; k < 50; ++k) {
            sim->reset(rng);
            const State s = stateFromVector(sim->saveState());
            const double heading = std::uniform_real_distribution<double>(0.0, 2 * kPi)(paper);
            const int goal = std::uniform_int_distribution<int>(0, 27)(paper);
            const size_t other = std::uniform_int_distribution<size_t>(0, 3)(paper);
            QCOMPARE(s.ego.heading, heading);
            QCOMPARE(s.ego.x, 0.0);
            QCOMPARE(s.ego.y, 0.0);
            QCOMPARE(s.goal, goal);
            QCOMPARE(s.other.x, other < 2 ? -30.0 : 30.0);
            QCOMPARE(s.other.y, other == 0 || other == 3 ? 4.0 : -4.0);
        }
        QCOMPARE(rng(), paper());
    }

    void theSpotsAreASetting()
    {
        using nlohmann::json;
        const json moved = {{"spots",
                             {{"per_side", 5},
                              {"first_x", -10.0},
                              {"spacing", 5.0},
                              {"width", 3.0},
                              {"inner_y", 6.0},
                              {"outer_y", 12.0}}},
                            {"goal_spot", 7}};
        const Layout lot = readLayout(moved);
        QCOMPARE(lot.spotCount(), 10);
        const Spot s7 = spot(7, lot); // the third spot of the row below the lane
        QCOMPARE(s7.x, 0.0);
        QCOMPARE(s7.y, -9.0);
        QCOMPARE(s7.heading, -kPi / 2);
        QVERIFY_THROWS_EXCEPTION(InputError, spot(10, lot));

        const auto env = makeParkingEnvironment(moved);
        QCOMPARE(env->settings().at("goal_spot"), json(7));
        QCOMPARE(makeParkingEnvironment(env->settings())->settings(), env->settings());
        const auto sim = env->makeSimulator();
        const auto paperSim = makeParkingEnvironment()->makeSimulator();
        std::mt19937_64 rng(3);
        std::array<float, kObservationSize - 1> obs{};
        std::array<double, 4> f{}, paperF{};
        for (int k = 0; k < 20; ++k) {
            sim->reset(rng);
            QCOMPARE(stateFromVector(sim->saveState()).goal, 7);
            sim->observe(obs);
            QCOMPARE(obs[kGoalOffset], 0.0f);
            QCOMPARE(obs[kGoalOffset + 1], -9.0f);
            sim->features(f);
            const State s = stateFromVector(sim->saveState());
            QCOMPARE(f[0], std::hypot(s.ego.x - 0.0, s.ego.y + 9.0));
            // The same state in the paper's lot measures to the paper's spot 7, (2, 14).
            paperSim->loadState(sim->saveState());
            paperSim->features(paperF);
            QCOMPARE(paperF[0], std::hypot(s.ego.x - 2.0, s.ego.y - 14.0));
            QCOMPARE(paperF[2], f[2]); // the walls did not move
        }
        // The scene draws the lot's spots.
        int spots = 0;
        for (const auto& shape : sim->scene().shapes)
            if (shape.role == "spot" || shape.role == "goal") {
                ++spots;
                QCOMPARE(shape.w, 3.0);
                QCOMPARE(shape.h, 6.0);
            }
        QCOMPARE(spots, 10);
    }

    void theWallsAreASetting()
    {
        using nlohmann::json;
        const json small = {
            {"walls", {{"x", 30.0}, {"y", 20.0}, {"thickness", 2.0}}},
            {"other_car", {{"starts", {{{"x", -25.0}, {"y", 4.0}, {"heading", 0.0}}}}}}};
        const Layout lot = readLayout(small);
        ParkingSim sim(lot), paperSim;
        State s = quietState();
        s.other = {-25.0, -4.0, 0.0, 0.0};
        // The inner face is at x = 29 now (34.5 in the paper's lot); the car reaches 2.5 ahead.
        s.ego = {26.4, 0.0, 0.0, 0.0};
        QVERIFY(!sim.contacts(s).egoWall);
        s.ego = {26.6, 0.0, 0.0, 0.0};
        QVERIFY(sim.contacts(s).egoWall);
        QVERIFY(!paperSim.contacts(s).egoWall);
        s.ego = {0.0, 17.9, kPi / 2, 0.0}; // the top wall's inner face is at y = 19
        QVERIFY(sim.contacts(s).egoWall);
        QVERIFY(!paperSim.contacts(s).egoWall);
        // d_ego_wall measures to the lot's centre lines.
        s.ego = {1.0, 2.0, 0.0, 0.0};
        QCOMPARE(featuresOf(s, lot).egoWall, 18.0);
        QCOMPARE(featuresOf(s).egoWall, 19.0);
        std::array<float, kObservationSize> obs{};
        encodeObservation(s, 0, obs, lot);
        QCOMPARE(featuresOfObservation(obs, lot).egoWall, 18.0);
        // And so does the environment's reading of stored observations.
        const auto env = makeParkingEnvironment(small);
        std::array<double, 4> read{};
        env->featuresOfObservation(std::span<const float>(obs.data(), kObservationSize - 1), read);
        QCOMPARE(read[2], 18.0);
        const env::Scene scene = sceneOf(s, lot);
        QCOMPARE(scene.width, 62.0);
        QCOMPARE(scene.height, 42.0);
        // The cars are drawn shifted by the lot's outer faces, (31, 21) here.
        int found = 0;
        for (const auto& shape : scene.shapes)
            if (shape.kind == env::Shape::Kind::Circle && shape.label == "ego") {
                QCOMPARE(shape.x, 1.0 + 31.0);
                QCOMPARE(shape.y, 2.0 + 21.0);
                ++found;
            } else if (shape.kind == env::Shape::Kind::Circle && shape.label == "other") {
                QCOMPARE(shape.x, -25.0 + 31.0);
                ++found;
            }
        QCOMPARE(found, 2);
    }

    void theStartsAreASetting()
    {
        using nlohmann::json;
        const json given = {
            {"start", {{"x", {-6.0, 4.0}}, {"y", {-3.0, -1.0}}, {"heading", {0.5, 1.0}}}},
            {"other_car",
             {{"starts", {{{"x", 10.0}, {"y", 5.0}, {"heading", 1.0}}}},
              {"speed", 0.0},
              {"max_acceleration", 0.0}}}};
        const auto env = makeParkingEnvironment(given);
        QCOMPARE(env->settings().at("start").at("y"), json::array({-3.0, -1.0}));
        QCOMPARE(makeParkingEnvironment(env->settings())->settings(), env->settings());
        const auto sim = env->makeSimulator();
        std::mt19937_64 rng(8);
        std::vector<double> xs;
        double lowX = 1e9, highX = -1e9;
        const std::array<float, 2> drive = {0.2f, 0.1f};
        for (int k = 0; k < 300; ++k) {
            sim->reset(rng);
            const State s = stateFromVector(sim->saveState());
            QVERIFY(s.ego.x >= -6.0 && s.ego.x <= 4.0);
            QVERIFY(s.ego.y >= -3.0 && s.ego.y <= -1.0);
            QVERIFY(s.ego.heading >= 0.5 && s.ego.heading <= 1.0);
            QCOMPARE(s.ego.speed, 0.0);
            lowX = std::min(lowX, s.ego.x);
            highX = std::max(highX, s.ego.x);
            // The other car is parked: it stays where it starts.
            QCOMPARE(s.other.x, 10.0);
            QCOMPARE(s.other.y, 5.0);
            QCOMPARE(s.other.heading, 1.0);
            sim->step(drive, rng);
            const State n = stateFromVector(sim->saveState());
            QCOMPARE(n.other.x, 10.0);
            QCOMPARE(n.other.speed, 0.0);
        }
        QVERIFY(lowX < -5.0 && highX > 3.0); // drawn over the whole range
        // A number fixes the value.
        const auto fixed = makeParkingEnvironment(json{{"start", {{"x", 3.0}, {"heading", 0.25}}}});
        QCOMPARE(fixed->settings().at("start").at("x"), json::array({3.0, 3.0}));
        const auto fixedSim = fixed->makeSimulator();
        fixedSim->reset(rng);
        QCOMPARE(stateFromVector(fixedSim->saveState()).ego.x, 3.0);
        QCOMPARE(stateFromVector(fixedSim->saveState()).ego.heading, 0.25);
    }

    void badLotSettingsAreNamed_data()
    {
        using nlohmann::json;
        QTest::addColumn<QString>("settings");
        QTest::addColumn<QString>("message");
        const auto row = [](const char* name, const json& settings, const char* message) {
            QTest::newRow(name) << QString::fromStdString(settings.dump()) << QString(message);
        };
        row("unknown", {{"spot", 1}},
            "spot: unknown setting (known: spots, goal_spot, walls, start, other_car)");
        row("unknown nested", {{"walls", {{"z", 1}}}},
            "walls.z: unknown setting (known: x, y, thickness)");
        row("not an object", {{"spots", 3}}, "spots: expected an object, got 3");
        row("a string", {{"walls", {{"x", "far"}}}}, "walls.x: expected a number, got \"far\"");
        row("a boolean", {{"spots", {{"width", true}}}},
            "spots.width: expected a number, got true");
        row("zero width", {{"spots", {{"width", 0}}}}, "spots.width: must be positive (m), got 0");
        row("negative thickness", {{"walls", {{"thickness", -1}}}},
            "walls.thickness: must be positive (m), got -1");
        row("per side", {{"spots", {{"per_side", 2.5}}}},
            "spots.per_side: expected an integer from 1 to 1000, got 2.5");
        row("overlapping spots", {{"spots", {{"spacing", 3}}}},
            "spots.spacing: must be at least the width (4 m), so that spots do not overlap, got 3");
        row("outer below inner", {{"spots", {{"outer_y", 9}}}},
            "spots.outer_y: must exceed inner_y (10 m), got 9");
        row("spots past the walls", {{"spots", {{"per_side", 16}}}},
            "spots: the rows span x from -28 to 36, but the spots must lie inside the walls "
            "(|x| <= 34.5, their inner faces)");
        row("spots past small walls", {{"walls", {{"y", 15}}}},
            "spots.outer_y: the spots must lie inside the walls (|y| <= 14.5, their inner faces), "
            "got 18");
        row("goal out of range", {{"goal_spot", 28}},
            "goal_spot: expected null (a uniform spot every episode) or a spot index from 0 to "
            "27, got 28");
        row("goal of fewer spots", {{"spots", {{"per_side", 3}}}, {"goal_spot", -1}},
            "goal_spot: expected null (a uniform spot every episode) or a spot index from 0 to "
            "5, got -1");
        row("start outside", {{"start", {{"x", {-40, 0}}}}},
            "start.x: must lie inside the walls (|x| < 34.5, their inner faces), got [-40, 0]");
        row("start on a wall", {{"start", {{"y", 20.5}}}},
            "start.y: must lie inside the walls (|y| < 20.5, their inner faces), got 20.5");
        row("reversed range", {{"start", {{"heading", {2, 1}}}}},
            "start.heading: the range's min exceeds its max, got [2, 1]");
        row("not a range", {{"start", {{"x", {1, 2, 3}}}}},
            "start.x: expected a number or a range [min, max], got [1,2,3]");
        row("no other car", {{"other_car", nullptr}},
            "other_car: expected an object, got null (the lot always has the other car; a "
            "parked one has one start, speed 0 and max_acceleration 0)");
        row("no starts", {{"other_car", {{"starts", json::array()}}}},
            "other_car.starts: expected a non-empty array of {x, y, heading}, got []");
        row("start without heading", {{"other_car", {{"starts", {{{"x", 1}, {"y", 2}}}}}}},
            "other_car.starts[0]: give x, y and heading");
        row("other start outside", {{"walls", {{"x", 30}}}},
            "other_car.starts[0].x: must lie inside the walls (|x| < 29.5, their inner faces), "
            "got -30");
        row("other speed", {{"other_car", {{"speed", 50}}}},
            "other_car.speed: must lie in [-40, 40] m/s, got 50");
        row("negative acceleration", {{"other_car", {{"max_acceleration", -1}}}},
            "other_car.max_acceleration: must not be negative (m/s^2), got -1");
    }

    void badLotSettingsAreNamed()
    {
        QFETCH(QString, settings);
        QFETCH(QString, message);
        try {
            makeParkingEnvironment(nlohmann::json::parse(settings.toStdString()));
            QFAIL("accepted");
        } catch (const env::SettingsError& e) {
            QCOMPARE(QString(e.what()), message);
        }
    }

    void theTaskRewardsAndEndsAsTheAutomatonSays()
    {
        const auto p = paperPredicates();
        const learn::ProductTask task = parkingTask(paperSpec(p), p, dense());
        QCOMPARE(task.obsDim(), 19);
        QVERIFY(task.actionSpace().kind == learn::ActionSpace::Kind::Box);
        QCOMPARE(task.actionSpace().size, 2);
        QCOMPARE(task.maxEpisodeSteps(), 250);
        QCOMPARE(task.envName(), std::string("parking"));
        ParkingTestEnv env(task);
        std::mt19937_64 rng(4);
        std::array<float, 19> obs{};
        const std::array<float, 2> coast = {0.0f, 0.0f};

        // Pending: the dense reward is beta * min(rho_F, rho_G).
        State s = quietState();
        s.ego = {0.0, 0.0, 0.0, 0.0};
        env.setState(s);
        auto step = env.step(coast, rng, obs);
        const auto [rhoF, rhoG] = task.partRobustness(featureVector(env.state()));
        QCOMPARE(rhoF, 1.0 - featuresOf(env.state()).egoGoal);
        QVERIFY(!step.terminated && !step.truncated);
        QVERIFY(std::abs(step.reward - 0.01 * std::min(rhoF, rhoG)) < 1e-12);

        // Rolling into the goal spot: the goal reward min(rho_F, rho_G) and the end.
        const Spot g = spot(s.goal);
        s.ego = {g.x, g.y - 0.7, kPi / 2, 2.0}; // 0.4 m on: 0.3 m from the centre
        env.setState(s);
        step = env.step(coast, rng, obs);
        QVERIFY(step.terminated);
        QCOMPARE(env.automatonState(), automaton::Fspa::kGoal);
        const auto [f2, g2] = task.partRobustness(featureVector(env.state()));
        QVERIFY(f2 > 0 && g2 > 0);
        QVERIFY(std::abs(step.reward - std::min(f2, g2)) < 1e-12);
        QCOMPARE(obs[18], 1.0f);

        // Close to a wall: the trap, paying rho_G < 0.
        s.ego = {0.0, 17.5, 0.0, 0.0};
        s.goal = 0;
        env.setState(s);
        step = env.step(coast, rng, obs);
        QVERIFY(step.terminated);
        QCOMPARE(env.automatonState(), automaton::Fspa::kTrap);
        QVERIFY(step.reward < 0.0);

        // A crash ends the episode whatever the formula says.
        const learn::ProductTask anyWall = parkingTask(logic::parseExplanation("F(psi_g) & G(psi_w | !psi_o)", p),
                                         p, dense());
        ParkingTestEnv crashEnv(anyWall);
        s.ego = {31.0, 0.0, 0.0, 10.0};
        crashEnv.setState(s);
        step = crashEnv.step(coast, rng, obs);
        QVERIFY(step.terminated && crashEnv.crashed());

        // The time limit truncates.
        s = quietState();
        s.t = 249;
        env.setState(s);
        step = env.step(coast, rng, obs);
        QVERIFY(step.truncated && !step.terminated);

        // An episode from reset runs and stays in the lot.
        env.reset(rng, obs);
        QCOMPARE(obs[6], 0.0f);
        int steps = 0;
        for (; steps < 250; ++steps) {
            const std::array<float, 2> a = {0.4f, 0.2f};
            const auto r = env.step(a, rng, obs);
            if (r.terminated || r.truncated)
                break;
        }
        QVERIFY(steps < 250);
        QVERIFY(std::abs(env.state().ego.x) < 35.0 && std::abs(env.state().ego.y) < 21.0);
    }

    // reward.end_penalty: a crash while the formula is pending costs the penalty (times the
    // scale) on top of the step's reward; ends decided by the automaton do not.
    void aCrashWhilePendingPaysTheEndPenalty()
    {
        const auto p = paperPredicates();
        auto priced = dense();
        priced.endPenalty = 3.0;
        priced.scale = 2.0;
        auto free = dense();
        free.scale = 2.0;
        std::array<float, 19> obs{};
        const std::array<float, 2> coast = {0.0f, 0.0f};
        const auto stepOnce = [&](const char* formula, const automaton::RewardConfig& reward,
                                  const State& s) {
            std::mt19937_64 rng(4); // the same other-car step for the priced and the free reward
            const learn::ProductTask task = parkingTask(logic::parseExplanation(formula, p), p, reward);
            ParkingTestEnv env(task);
            env.setState(s);
            const auto step = env.step(coast, rng, obs);
            return std::make_tuple(step, env.crashed(), env.automatonState());
        };
        // Into the east wall at 10 m/s with a formula that allows walls: pending when it ends.
        State s = quietState();
        s.ego = {31.0, 0.0, 0.0, 10.0};
        const char* anyWall = "F(psi_g) & G(psi_w | !psi_o)";
        const auto [a, crashedA, qA] = stepOnce(anyWall, free, s);
        const auto [b, crashedB, qB] = stepOnce(anyWall, priced, s);
        QVERIFY(crashedA && crashedB && a.terminated && a.envEnded);
        QCOMPARE(qA, automaton::Fspa::kPending);
        QCOMPARE(qB, automaton::Fspa::kPending);
        QVERIFY(std::abs(b.reward - (a.reward - 6.0)) < 1e-12);
        // The same crash with G(!psi_w) is the trap: its reward, no end penalty on top.
        const char* noWall = "F(psi_g) & G(!psi_w)";
        const auto [c, crashedC, qC] = stepOnce(noWall, free, s);
        const auto [d, crashedD, qD] = stepOnce(noWall, priced, s);
        QVERIFY(crashedC && crashedD);
        QCOMPARE(qD, automaton::Fspa::kTrap);
        QCOMPARE(d.reward, c.reward);
        // A step that does not end the episode is not charged.
        s = quietState();
        s.ego = {0.0, 0.0, 0.0, 0.0};
        const auto [e, crashedE, qE] = stepOnce(anyWall, free, s);
        const auto [f, crashedF, qF] = stepOnce(anyWall, priced, s);
        QVERIFY(!crashedF && !f.terminated);
        QCOMPARE(f.reward, e.reward);
    }

    void relabellingAgreesWithTheEnvironment()
    {
        const auto p = paperPredicates();
        const learn::ProductTask task = parkingTask(paperSpec(p), p, dense());
        QVERIFY(task.goalConditioned());
        QCOMPARE(task.goalLayout().offset, kGoalOffset);
        QCOMPARE(task.goalLayout().dim, 6);
        ParkingTestEnv env(task);
        std::mt19937_64 rng(11);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        std::array<float, 19> obs{}, next{};
        std::array<float, 6> achieved{};
        int checked = 0, crashes = 0, goals = 0, traps = 0, relabelledGoals = 0;
        for (int episode = 0; episode < 200; ++episode) {
            env.reset(rng, obs);
            for (;;) {
                // Full throttle now and then, so that walls and the other car get hit.
                const std::array<float, 2> a = {episode % 3 == 0 ? 1.0f : u(rng), u(rng)};
                const auto step = env.step(a, rng, next);
                const Features truth = featuresOf(env.state());
                const Features read = featuresOfObservation(next);
                QVERIFY(std::abs(read.egoGoal - truth.egoGoal) < 1e-4);
                QVERIFY(std::abs(read.egoOther - truth.egoOther) < 1e-4);
                QVERIFY(std::abs(read.egoWall - truth.egoWall) < 1e-4);
                QVERIFY(std::abs(read.egoOtherGap - truth.egoOtherGap) < 1e-4);
                QCOMPARE(step.envEnded, env.crashed());
                const auto [rhoF, rhoG] = task.partRobustness(featureVector(env.state()));
                // Away from the thresholds, float rounding cannot flip a predicate.
                if (std::abs(rhoF) > 1e-4 && std::abs(rhoG) > 1e-4) {
                    // The real goal: the same reward, ending and automaton state.
                    auto copy = next;
                    copy[kAutomatonOffset] = 7.0f;
                    const auto same = task.relabel(copy, step.envEnded);
                    QVERIFY(std::abs(same.reward - step.reward) <
                            1e-4 * (1 + std::abs(step.reward)));
                    QCOMPARE(same.terminated, step.terminated);
                    QCOMPARE(copy[kAutomatonOffset], next[kAutomatonOffset]);
                    ++checked;
                }
                // The goal this step achieved: at the goal, unless G failed or it crashed.
                env.achievedGoal(achieved);
                QCOMPARE(achieved[2], 0.0f);
                QVERIFY(std::abs(std::hypot(achieved[4], achieved[5]) - 1.0f) < 1e-5);
                auto hindsight = next;
                std::copy(achieved.begin(), achieved.end(), hindsight.begin() + kGoalOffset);
                const auto h = task.relabel(hindsight, step.envEnded);
                QVERIFY(h.terminated);
                if (rhoG > 1e-4) {
                    QCOMPARE(hindsight[kAutomatonOffset], float(automaton::Fspa::kGoal));
                    QVERIFY(h.reward > 0.0);
                    ++relabelledGoals;
                }
                crashes += env.crashed();
                goals += env.automatonState() == automaton::Fspa::kGoal;
                traps += env.automatonState() == automaton::Fspa::kTrap;
                if (step.terminated || step.truncated)
                    break;
                obs = next;
            }
        }
        QVERIFY(checked > 5000);
        QVERIFY(traps > 20);
        QVERIFY(relabelledGoals > 1000);
        QVERIFY(crashes > 20);
        qInfo("%d transitions checked, %d traps, %d crashes, %d real goals", checked, traps,
              crashes, goals);

        // A crash stays terminal whatever goal is asked for, and pays what the automaton says.
        State s = quietState();
        s.ego = {31.0, 0.0, 0.0, 10.0};
        const learn::ProductTask anyWall = parkingTask(logic::parseExplanation("F(psi_g) & G(psi_w | !psi_o)", p),
                                         p, dense());
        ParkingTestEnv crashEnv(anyWall);
        crashEnv.setState(s);
        const auto crash = crashEnv.step(std::array<float, 2>{0.0f, 0.0f}, rng, next);
        QVERIFY(crash.envEnded && crash.terminated);
        next[kAutomatonOffset] = 0.0f;
        QVERIFY(anyWall.relabel(next, true).terminated);
        QCOMPARE(next[kAutomatonOffset], float(automaton::Fspa::kPending));
        QVERIFY(!anyWall.relabel(next, false).terminated);
    }

    void unknownFeaturesAreNamed()
    {
        const logic::PredicateSet p(
            {{"psi_g", "d_ego_goal", 1.0, ""}, {"psi_x", "d_ba_ra", 1.0, ""}});
        try {
            learn::ProductTask task = parkingTask(logic::parseExplanation("F(psi_g) & G(psi_x)", p), p, dense());
            QFAIL("no error");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()), QString("predicate 'psi_x': unknown feature 'd_ba_ra' for "
                                                "parking (known: d_ego_goal, d_ego_other, "
                                                "d_ego_wall, d_ego_other_gap)"));
        }
    }

    void theSceneShowsTheLot()
    {
        State s = quietState();
        s.ego = {3.0, -2.0, 1.0, 0.0};
        const env::Scene scene = sceneOf(s);
        QCOMPARE(scene.width, 71.0);
        QCOMPARE(scene.height, 43.0);
        int walls = 0, spots = 0, goals = 0, egoLines = 0;
        const env::Shape* ego = nullptr;
        for (const auto& shape : scene.shapes) {
            walls += shape.role == "wall";
            spots += shape.role == "spot" || shape.role == "goal";
            goals += shape.role == "goal";
            egoLines += shape.role == "agent-blue" && shape.kind == env::Shape::Kind::Line;
            if (shape.kind == env::Shape::Kind::Circle && shape.label == "ego")
                ego = &shape;
        }
        QCOMPARE(walls, 4);
        QCOMPARE(spots, 28);
        QCOMPARE(goals, 1);
        QCOMPARE(egoLines, 4);
        QVERIFY(ego);
        QCOMPARE(ego->x, 3.0 + 35.5);
        QCOMPARE(ego->y, -2.0 + 21.5);
        QCOMPARE(ego->heading, 1.0);
        QVERIFY(scene.caption.find("d_ego_goal") != std::string::npos);
    }
};

QTEST_APPLESS_MAIN(TestParking)
#include "tst_parking.moc"
