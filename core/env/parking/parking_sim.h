#pragma once

#include "parking.h"

#include <memory>
#include <random>
#include <span>

namespace ltlens::env::parking {

// The parking lot as a Box2D world: four static walls and the two cars as sensor bodies whose
// poses come from the bicycle model. Box2D's contacts tell when a car touches a wall or the
// other car. One simulator per thread; it keeps no episode state between calls (the State does),
// and every random draw comes from the caller's generator.
class ParkingSim {
public:
    explicit ParkingSim(const Layout& lot = paperLayout());
    ~ParkingSim();
    ParkingSim(const ParkingSim&) = delete;
    ParkingSim& operator=(const ParkingSim&) = delete;

    // The ego car standing at a uniform pose of the lot's start ranges (the paper's: (0, 0),
    // heading uniform in [0, 2 pi)); the goal the lot's goal spot or a uniform one; the other car
    // at one of the lot's other-car starts (the paper's: (-30, 4) and (-30, -4) driving right,
    // (30, -4) and (30, 4) driving left), at its speed (5 m/s). Draws in that order, and only
    // for what is not fixed.
    State reset(std::mt19937_64& rng);

    struct StepResult {
        State next;
        bool hitWall = false;  // the ego car touched a wall
        bool hitOther = false; // the ego car touched the other car
        bool crashed() const { return hitWall || hitOther; }
    };
    // One policy step: the action (acceleration, steering in [-1, 1], clipped) is held for three
    // 15 Hz frames; the other car draws a new acceleration in [-5, 5] every frame. Stops at the
    // frame where the ego car first touches something.
    StepResult step(const State& s, std::span<const float> action, std::mt19937_64& rng);

    struct Contacts {
        bool egoWall = false;
        bool egoOther = false;
        bool otherWall = false;
    };
    // What touches what in this state, from Box2D.
    Contacts contacts(const State& s);

    const Layout& layout() const { return m_lot; }

private:
    Layout m_lot;
    struct World;
    std::unique_ptr<World> m_world;
};

} // namespace ltlens::env::parking
