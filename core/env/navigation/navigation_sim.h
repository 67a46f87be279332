#pragma once

#include "navigation.h"

#include <memory>
#include <random>
#include <span>

namespace ltlens::env::navigation {

// The arena as a Box2D world: four static walls, the car as a dynamic box driven by two wheel
// forces with its sideways slip cancelled every sub-step (so it rolls like a wheeled car), and
// the vase as a dynamic circle the car can push. The goal and the hazards are regions the car
// drives into, decided by the distance of its centre (Safety-Gymnasium's rule), so they need no
// Box2D bodies. One simulator per thread; the random generator is the caller's.
class NavigationSim {
public:
    NavigationSim();
    ~NavigationSim();
    NavigationSim(const NavigationSim&) = delete;
    NavigationSim& operator=(const NavigationSim&) = delete;

    // A new random layout (sampleLayout) with everything at rest.
    const State& reset(std::mt19937_64& rng);
    // Rebuilds the world in `s`: the same state always continues the same way.
    void setState(const State& s);
    const State& state() const;

    struct StepResult {
        bool hazard = false;      // the car's centre entered a hazard
        bool goal = false;        // the car's centre is inside the goal
        bool touchedVase = false; // Box2D reported a contact between car and vase
    };
    // One policy step (0.05 s, five Box2D steps) with wheel forces from the action in [-1, 1]^2
    // (clipped).
    StepResult step(std::span<const float> action);

private:
    struct World;
    std::unique_ptr<World> m_world;
    State m_state;
};

} // namespace ltlens::env::navigation
