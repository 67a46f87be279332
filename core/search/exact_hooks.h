#pragma once

#include "experiment/experiment.h"
#include "learn/rl/rl_config.h"
#include "logic/explanation.h"
#include "policy/policy_file.h"

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <stop_token>
#include <string>

namespace ltlens::search {

struct RunSetup;

// A target trained on an exact model, with its exact episode statistics.
struct ExactTarget {
    learn::TrainStats stats;
    bool rl = false; // trained by an RL learner (else: soft value iteration's sweeps)
    double expectedReturn = 0.0;
    double goalProbability = 0.0;
    double trapProbability = 0.0;
    double meanLength = 0.0;
    // Writes the policy file, with the spec as its attribute.
    std::function<void(const std::filesystem::path&, policy::TorchScriptPolicy::Format)> save;
};

struct LearnerBenchOptions {
    std::string spec;         // the formula the learner is trained for
    std::int64_t steps = 0;   // environment steps of the RL run
    bool paperSettings = false; // the paper's settings instead of the experiment's
};

// What an environment with an exact (enumerated) model gives the search layer besides its SDK
// descriptor. Built-in environments register theirs in the list of built-ins.
struct ExactHooks {
    // Everything a run needs: the model, the target's action distributions, the exact evaluator
    // and the views of its states. `policyOverride` replaces the experiment's target.
    RunSetup (*prepare)(const Experiment& experiment,
                        const std::optional<std::filesystem::path>& policyOverride,
                        std::stop_token stop) = nullptr;
    // train-target: optimises `spec` (`canonical` is its canonical text) with the experiment's
    // learner on the exact model.
    ExactTarget (*trainTarget)(const Experiment& experiment, const logic::Explanation& spec,
                               const std::string& canonical,
                               const learn::ProgressCallback& progress,
                               std::stop_token stop) = nullptr;
    // bench-learners: the learners' throughput on this environment, printed to `out`.
    void (*benchLearners)(const Experiment& experiment, const LearnerBenchOptions& options,
                          std::ostream& out, std::stop_token stop) = nullptr;
};

} // namespace ltlens::search
