#pragma once

#include <ltlens/scene.h>

#include <array>
#include <random>
#include <span>
#include <string>
#include <vector>

// The paper's third experiment as a 2-D counterpart of Safety-Gymnasium's CarGoal
// level 1: a differential-drive car in a 3 m x 3 m arena must reach a goal circle among eight
// hazard circles and one pushable vase. World coordinates in metres, the arena spans
// [-1.5, 1.5]^2, heading 0 points along +x and grows towards +y.
namespace ltlens::env::navigation {

constexpr double kArenaHalf = 1.5;
constexpr double kWallThickness = 0.1; // static walls just outside the arena
constexpr int kHazardCount = 8;
constexpr double kGoalRadius = 0.3;
constexpr double kHazardRadius = 0.2;
constexpr double kVaseRadius = 0.1;
// Placement keep-outs (Safety-Gymnasium's): no two keep-out circles overlap.
constexpr double kGoalKeepout = 0.305;
constexpr double kHazardKeepout = 0.18;
constexpr double kVaseKeepout = 0.15;
constexpr double kRobotKeepout = 0.4;
// The car: a 0.2 m x 0.16 m body of 1 kg with two wheels 0.16 m apart, each pushing with up to
// kWheelForce along the heading. Linear damping 2/s makes full throttle settle at 0.5 m/s.
constexpr double kRobotLength = 0.2;
constexpr double kRobotWidth = 0.16;
constexpr double kRobotMass = 1.0;
constexpr double kWheelForce = 0.5;     // N per wheel at action 1
constexpr double kLinearDamping = 2.0;  // 1/s
constexpr double kAngularDamping = 5.0; // 1/s
constexpr double kVaseMass = 0.2;       // kg
constexpr double kVaseDamping = 3.0;    // 1/s: floor friction of the vase
constexpr int kSubsteps = 5;            // Box2D steps per policy step
constexpr double kStepSeconds = 0.05;   // policy at 20 Hz
constexpr int kMaxSteps = 500;
// Pseudo-lidars (Safety-Gymnasium's): 16 bins around the robot, value max(0, 1 - d / 3) of the
// nearest object's centre in each bin, with aliasing into the two neighbouring bins.
constexpr int kLidarBins = 16;
constexpr double kLidarRange = 3.0;

// Observation layout (57 floats):
//   [0, 9)    body sensors: acceleration (body frame, x forward, y left) 2, velocity (body
//             frame) 2, angular rate 1, cos and sin of the heading 2, left and right wheel
//             speeds 2
//   [9, 25)   goal lidar, [25, 41) hazards lidar, [41, 57) vase lidar; bin k covers angles
//             [k, k + 1) * 2 pi / 16 counter-clockwise from the heading
// The automaton state is not observed (as in the reference code): with F(.) & G(.) a policy
// acts only while it is pending.
constexpr int kBodyBlock = 9;
constexpr int kGoalLidarOffset = kBodyBlock;
constexpr int kHazardLidarOffset = kGoalLidarOffset + kLidarBins;
constexpr int kVaseLidarOffset = kHazardLidarOffset + kLidarBins;
constexpr int kObservationSize = kVaseLidarOffset + kLidarBins;
constexpr int kActionDim = 2; // left and right wheel forces in [-1, 1]

struct Point {
    double x = 0.0;
    double y = 0.0;
};

struct Body {
    double x = 0.0;
    double y = 0.0;
    double heading = 0.0;
    double vx = 0.0; // world frame
    double vy = 0.0;
    double omega = 0.0;
};

struct State {
    Body robot;
    Body vase;
    Point goal;
    std::array<Point, kHazardCount> hazards{};
    double ax = 0.0; // the robot's last acceleration, world frame (for the accelerometer)
    double ay = 0.0;
    int t = 0; // policy steps taken
};

// A random layout: the goal, the hazards, the vase and the robot at uniform positions inside the
// arena (kept a keep-out radius from its edges) such that no two keep-out circles overlap, the
// robot heading uniform in [0, 2 pi), everything at rest.
State sampleLayout(std::mt19937_64& rng);

// Lidar of a set of object centres seen from a pose: 16 values in [0, 1].
std::array<float, kLidarBins> lidar(const Body& from, std::span<const Point> objects);

// The distance between the robot's body (a rotated rectangle) and the vase's surface; 0 when
// they touch.
double robotVaseGap(const Body& robot, const Body& vase);

// Feature values for predicates: d_robot_goal (centre to the goal's centre), d_robot_hazards
// (centre to the nearest hazard centre), d_robot_vase (robotVaseGap, so psi_vs means touching;
// the reference code measured to the vase centre, which the car can never come within 0.1 of).
struct Features {
    double robotGoal = 0.0;
    double robotHazards = 0.0;
    double robotVase = 0.0;
};
Features featuresOf(const State& s);
const std::vector<std::string>& featureNames(); // d_robot_goal, d_robot_hazards, d_robot_vase
double featureValue(const Features& f, int index);

bool insideHazard(const State& s); // the robot's centre is inside a hazard circle
bool atGoal(const State& s);       // the robot's centre is inside the goal circle

// Left and right wheel speeds along the heading (m/s).
std::array<double, 2> wheelSpeeds(const Body& robot);

void encodeObservation(const State& s, std::span<float> out);

// Drawing of a state for the GUI: arena, goal, hazards, vase, robot with its heading and the
// lidar directions of the nearest objects.
Scene sceneOf(const State& s);

} // namespace ltlens::env::navigation
