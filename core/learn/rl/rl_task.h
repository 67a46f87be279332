#pragma once

#include <ltlens/environment.h>

#include "learn/soft_vi.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <stop_token>
#include <string>

namespace ltlens::learn {

// Actions of a task: a discrete set (the action is an index) or a box [-1, 1]^size.
using ActionSpace = env::ActionSpace;

// Where the desired goal sits inside the observation of a goal-conditioned task, for hindsight
// relabelling (HER): obs[offset .. offset + dim) is the desired goal.
using GoalLayout = env::GoalLayout;

// A fixed (not learnt) map from a task's observation to a learner's network input, written as the
// body of a TorchScript function `features(obs: Tensor[B, obs_dim]) -> Tensor[B, dim]`. The
// learner trains on it and writes the same source into the policy file, so the file still takes
// the environment's documented observation and computes exactly what the network was trained on.
struct InputFeatures {
    std::string name;
    int dim = 0;
    std::string body; // TorchScript statements, indented by four spaces, ending in `return`
    int cellsRows = 0, cellsCols = 0; // "cells": the board, for the weights-only policy format
};

// One running episode of a task. Stepped by one learner thread; the random generator is the
// caller's, so a seed fixes every draw.
class RlEnv {
public:
    virtual ~RlEnv() = default;
    // Starts an episode and writes its first observation.
    virtual void reset(std::mt19937_64& rng, std::span<float> obs) = 0;
    struct Step {
        double reward = 0.0;
        bool terminated = false; // the episode ended (goal, trap, death): no bootstrap
        bool truncated = false;  // the time limit ended it: bootstrap from the last observation
        // The environment itself ended the episode (a crash), whatever goal was asked for:
        // hindsight relabelling keeps such a transition terminal.
        bool envEnded = false;
    };
    // action: one entry (the index) for discrete tasks, `size` entries in [-1, 1] for box tasks.
    // Writes the next observation (the last one when the episode ends).
    virtual Step step(std::span<const float> action, std::mt19937_64& rng,
                      std::span<float> obs) = 0;
    // Goal-conditioned tasks: the goal the last step achieved (GoalLayout::dim values).
    virtual void achievedGoal(std::span<float> /*out*/) const {}
};

// A product task: an environment with a candidate's automaton folded into its reward and
// termination. Immutable and shared by every environment instance and learner thread.
class RlTask {
public:
    virtual ~RlTask() = default;
    virtual std::string envName() const = 0; // the policy file's ltlens_env
    virtual int obsDim() const = 0;
    virtual ActionSpace actionSpace() const = 0;
    virtual int maxEpisodeSteps() const = 0;
    virtual std::unique_ptr<RlEnv> makeEnv() const = 0;
    // Input features a learner may ask for by name (learner.ppo.features); none by default.
    virtual std::optional<InputFeatures> inputFeatures(const std::string& /*name*/) const
    {
        return std::nullopt;
    }

    // Tasks over an enumerable product solve soft value iteration on it exactly (the soft-vi
    // learner); the others return nothing, and soft-vi refuses them.
    virtual std::optional<SoftViSolution> solveExactly(const SoftViConfig& /*config*/,
                                                       std::stop_token /*stop*/) const
    {
        return std::nullopt;
    }

    // Goal-conditioned tasks (HER) override both.
    virtual bool goalConditioned() const { return false; }
    virtual GoalLayout goalLayout() const { return {}; }
    // Relabels a stored transition with another goal: `next` is its next observation with the
    // new desired goal already written at goalLayout(); returns the reward and termination the
    // transition would have had for that goal, and rewrites whatever else in `next` depends on
    // the goal (an automaton state). `envEnded` is the stored Step::envEnded.
    virtual RlEnv::Step relabel(std::span<float> /*next*/, bool /*envEnded*/) const { return {}; }
};

} // namespace ltlens::learn
