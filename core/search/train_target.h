#pragma once

#include "experiment/experiment.h"
#include "learn/rl/rl_config.h"
#include "logic/explanation.h"
#include "policy/policy_file.h"

#include <filesystem>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>

namespace ltlens::search {

// A target policy trained for a spec (or for the environment's own reward) with the
// experiment's learner, and its episode statistics: exact on an enumerated model, from the
// experiment's number of Monte-Carlo episodes of the mean action on a simulator.
struct TrainedTarget {
    learn::TrainStats stats;
    std::string trainedFor; // the canonical spec, or "the goal-progress reward"
    bool rl = false;        // trained by an RL learner (else: soft value iteration's sweeps)
    bool exact = false;
    int episodes = 0; // Monte-Carlo episodes behind the figures (0 when exact)
    double expectedReturn = 0.0;
    // The automaton's goal and trap; NaN for a target trained for the environment's reward.
    double goalProbability = 0.0;
    double trapProbability = 0.0;
    double meanLength = 0.0;
    // Simulators only (else NaN): episodes that ended in a failure or at the environment's goal.
    double crashProbability = 0.0;
    double arrivalProbability = 0.0;
    // Writes the policy file (with the spec as its attribute when there is one).
    std::function<void(const std::filesystem::path&, policy::TorchScriptPolicy::Format)> save;
};

// Trains a target for `spec`, or for the environment's own reward when `spec` is empty.
// InputError (naming `experimentName`) for a finite model without target training, or a
// reward-trained target of an environment without a reward of its own.
TrainedTarget trainTarget(const Experiment& experiment,
                          const std::optional<logic::Explanation>& spec,
                          const learn::ProgressCallback& progress, std::stop_token stop);

// Saves the policy under a temporary name next to `file` and renames it once complete, so a
// failed save never leaves a truncated policy file; errors name `file`.
void saveTargetAtomically(const TrainedTarget& target, const std::filesystem::path& file,
                          policy::TorchScriptPolicy::Format format);

// The learning curve as CSV, one row per reported point.
std::string trainingCurveCsv(const learn::TrainStats& stats);

} // namespace ltlens::search
