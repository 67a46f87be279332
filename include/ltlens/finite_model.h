#pragma once

// A finite model of an environment: enumerable states, discrete actions and sparse transition
// probabilities. With one, ltlens explains a policy exactly: each candidate's policy is the
// soft-optimal policy of the product with its automaton (soft value iteration, no sampling and
// no training noise), compared with the target on every state.

#include <ltlens/scene.h>

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace ltlens::env {

struct Feature;

struct FiniteModel {
    int stateCount = 0;
    int actionCount = 0;
    std::vector<std::string> actionNames; // optional, one per action

    // Transitions in compressed rows: row r = s * actionCount + a holds the successors
    // next[rowStart[r] .. rowStart[r + 1]) with their probabilities, which sum to 1.
    // A terminal state's rows are empty.
    std::vector<std::int64_t> rowStart; // stateCount * actionCount + 1 offsets
    std::vector<std::int32_t> next;
    std::vector<double> probability;

    std::vector<std::pair<std::int32_t, double>> initial; // (state, probability), summing to 1
    // Arriving in a terminal state ends the episode (after the automaton has read its
    // features: a goal state satisfies F, a hole violates G).
    std::vector<std::uint8_t> terminal; // per state, 0 or 1
    int horizon = 0;                    // policy steps per episode at most

    // The features' values per state, row-major: featureValues[s * featureCount + k].
    int featureCount = 0;
    std::vector<double> featureValues;

    // Optional views for the explorer: a state's caption and its drawing.
    std::function<std::string(int state)> caption;
    std::function<Scene(int state)> scene;
    // Optional: the observation a neural target policy sees in state s
    // (Environment::observationSize floats). Without it only table policies are compared.
    std::function<void(int state, std::span<float> obs)> observe;

    double feature(int s, int k) const
    {
        return featureValues[static_cast<std::size_t>(s) * static_cast<std::size_t>(featureCount) +
                             static_cast<std::size_t>(k)];
    }
};

} // namespace ltlens::env
