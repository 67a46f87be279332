#pragma once

#include "learn/rl/product_task.h"

#include <ltlens/environment.h>

#include <random>
#include <stop_token>

namespace ltlens::search {

// Steps per second of an environment on one thread with uniformly random actions, without
// learning: the figures of `ltlens-cli bench-env` and of the plugin-overhead benchmark.
struct StepTiming {
    long long steps = 0;
    long long episodes = 0;
    double seconds = 0.0;
    double stepsPerSecond() const { return seconds > 0.0 ? static_cast<double>(steps) / seconds : 0.0; }
};

// The simulator alone; an episode restarts when the environment ends it or at its time limit.
StepTiming timeSimulator(const env::Environment& environment, long long steps, std::mt19937_64& rng,
                         std::stop_token stop = {});
// The product task as learners step it: the simulator with automaton, reward and observation.
StepTiming timeProduct(const learn::ProductTask& task, long long steps, std::mt19937_64& rng,
                       std::stop_token stop = {});

} // namespace ltlens::search
