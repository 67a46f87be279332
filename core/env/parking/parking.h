#pragma once

#include <ltlens/scene.h>

#include <array>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

// The paper's parking experiment: a car parks in one of 28 spots of a walled lot
// while another car drives along the lane. World coordinates in metres, as highway-env's parking
// scenario: the lane runs along y = 0, the spots are above (y in [10, 18]) and below
// (y in [-18, -10]), walls at y = +-21 and x = +-35. That is the default Layout; the
// environment's settings change it.
namespace ltlens::env::parking {

// The paper's lot, the defaults of Layout.
constexpr int kSpotsPerSide = 14;
constexpr int kSpotCount = 2 * kSpotsPerSide;
constexpr double kSpotWidth = 4.0;
constexpr double kSpotFirstX = -26.0; // centre of the leftmost spot of each row
constexpr double kSpotInner = 10.0;   // |y| where a spot begins
constexpr double kSpotOuter = 18.0;   // |y| where it ends
constexpr double kWallX = 35.0;       // centre lines of the four 1 m thick walls
constexpr double kWallY = 21.0;
constexpr double kWallThickness = 1.0;
constexpr double kCarLength = 5.0;
constexpr double kCarWidth = 2.0;
constexpr double kMaxSpeed = 40.0;                       // m/s, either direction
constexpr double kMaxAcceleration = 5.0;                 // m/s^2 at action 1
constexpr double kMaxSteering = 0.785398163397448309616; // pi / 4 rad at action 1
constexpr int kSimulationHz = 15;
constexpr int kPolicyHz = 5;
constexpr int kFramesPerStep = kSimulationHz / kPolicyHz;
constexpr int kMaxSteps = 250;                // 50 s at 5 Hz
constexpr double kVelocityScale = 5.0;        // observation velocities are divided by this
constexpr double kOtherSpeed = 5.0;           // the other car's start speed
constexpr double kOtherMaxAcceleration = 5.0; // its random walk, drawn every frame

// Observation layout (19 floats, as the paper's s in R^19):
//   [0, 6)   the other car relative to the ego car: dx, dy, dvx / 5, dvy / 5, cos h, sin h
//            (positions and velocities relative, its heading absolute)
//   [6, 12)  the ego car: x, y, vx / 5, vy / 5, cos h, sin h
//   [12, 18) the goal spot: x, y, 0, 0, cos h, sin h
//   [18]     the automaton state (0 pending; goal and trap end the episode)
constexpr int kObservationSize = 19;
constexpr int kOtherOffset = 0;
constexpr int kEgoOffset = 6;
constexpr int kGoalOffset = 12;
constexpr int kAutomatonOffset = 18;
constexpr int kGoalBlock = 6;
constexpr int kActionDim = 2; // [acceleration, steering] in [-1, 1]

struct Vehicle {
    double x = 0.0;
    double y = 0.0;
    double heading = 0.0; // radians, 0 along +x, growing towards +y
    double speed = 0.0;   // m/s along the heading (negative: reversing)
};

struct Spot {
    double x = 0.0;
    double y = 0.0;
    double heading = 0.0;
};

// A start value's interval, drawn uniformly; min == max fixes it and draws nothing, so that the
// paper's fixed ego position consumes no random numbers.
struct Range {
    double min = 0.0;
    double max = 0.0;
};

struct OtherStart {
    double x = 0.0;
    double y = 0.0;
    double heading = 0.0;
};

// The lot as environment.settings describe it (docs/environments/parking.md); the defaults are
// the paper's lot, and each computation at them is the one the fixed lot made.
struct Layout {
    // Two rows of spotsPerSide spots, centred at x = spotFirstX + column * spotSpacing: k below
    // spotsPerSide above the lane (heading +pi/2), the rest below it (heading -pi/2); each is
    // spotWidth wide and spans |y| from spotInner to spotOuter.
    int spotsPerSide = kSpotsPerSide;
    double spotFirstX = kSpotFirstX;
    double spotSpacing = kSpotWidth;
    double spotWidth = kSpotWidth;
    double spotInner = kSpotInner;
    double spotOuter = kSpotOuter;
    std::optional<int> goalSpot; // none: a uniform spot every episode
    // The four walls' centre lines at x = +-wallX and y = +-wallY.
    double wallX = kWallX;
    double wallY = kWallY;
    double wallThickness = kWallThickness;
    // The ego car's start, standing.
    Range startX;
    Range startY;
    Range startHeading{0.0, 2.0 * std::numbers::pi};
    // The other car starts at one of these, uniformly, at otherSpeed, and draws its acceleration
    // uniformly in [-otherMaxAcceleration, otherMaxAcceleration] every frame. The reference code
    // lists (30, -4) twice and never starts at (30, 4); taken as a slip, the four lane ends are
    // used once each.
    std::vector<OtherStart> otherStarts = {{-30.0, 4.0, 0.0},
                                           {-30.0, -4.0, 0.0},
                                           {30.0, -4.0, std::numbers::pi},
                                           {30.0, 4.0, std::numbers::pi}};
    double otherSpeed = kOtherSpeed;
    double otherMaxAcceleration = kOtherMaxAcceleration;

    int spotCount() const { return 2 * spotsPerSide; }
};

// The paper's lot: the defaults of every function that takes a Layout.
const Layout& paperLayout();

struct State {
    Vehicle ego;
    Vehicle other;
    int goal = 0;              // spot index, 0 .. Layout::spotCount() - 1
    int t = 0;                 // policy steps taken
    bool otherCrashed = false; // the other car hit a wall: it brakes to a stop, as in highway-env
};

// Spot k of the lot; in the paper's, k < 14 above the lane (heading +pi/2), k >= 14 below it
// (heading -pi/2), both from x = -26 to 26 in steps of 4.
Spot spot(int k, const Layout& lot = paperLayout());

// One frame of highway-env's kinematic bicycle model: slip angle beta = atan(tan(delta) / 2),
// position += v [cos(h + beta), sin(h + beta)] dt, heading += v sin(beta) / (L / 2) dt, then
// speed += a dt, with the acceleration cut so that |speed| stays within kMaxSpeed.
Vehicle bicycleStep(const Vehicle& v, double acceleration, double steering, double dt);

// The gap between two cars' bodies (5 m x 2 m rectangles): 0 when they touch or overlap, else the
// shortest distance between their outlines.
double carGap(const Vehicle& a, const Vehicle& b);

// Feature values for predicates, by name: d_ego_goal (centre to spot centre), d_ego_other (centre
// to centre, what the reference code meant: it computed |2 ego - other|), d_ego_wall (ego centre
// to the nearest wall's centre line, as the reference code measures it; psi_w at 4 m holds
// before any corner can touch a wall), d_ego_other_gap (carGap, the gap between the bodies: the
// paper's psi_o at 3 m of the centres lets the 5 m cars collide unnoticed, end to end at 5 m;
// a predicate on the gap cannot).
struct Features {
    double egoGoal = 0.0;
    double egoOther = 0.0;
    double egoWall = 0.0;
    double egoOtherGap = 0.0;
};
Features featuresOf(const State& s, const Layout& lot = paperLayout());
// The same features read back from an observation (hindsight relabelling changes the goal block
// of stored observations); equal to featuresOf up to the observation's float rounding.
Features featuresOfObservation(std::span<const float> obs, const Layout& lot = paperLayout());
// d_ego_goal, d_ego_other, d_ego_wall, d_ego_other_gap
const std::vector<std::string>& featureNames();
double featureValue(const Features& f, int index);

void encodeObservation(const State& s, double automatonState, std::span<float> out,
                       const Layout& lot = paperLayout());

// Drawing of a state for the GUI: walls, spots, the goal, both cars with their headings.
Scene sceneOf(const State& s, const Layout& lot = paperLayout());

} // namespace ltlens::env::parking
