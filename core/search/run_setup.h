#pragma once

#include "ctf_setup.h"
#include "evaluation.h"
#include "experiment/experiment.h"
#include "sampled_evaluator.h"

#include <filesystem>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>

namespace ltlens::search {

// What a search, an exhaustive run or an evaluation needs, for any environment.
struct RunSetup {
    std::shared_ptr<const Evaluator> evaluator;
    std::optional<logic::Explanation> targetSpec;
    std::string targetDescription; // where the target came from, for reports
    double setupSeconds = 0.0;
    bool uniformTarget = false;          // CtfSetup::uniformTarget (capture-the-flag only)
    std::shared_ptr<const CtfSetup> ctf; // capture-the-flag only: the exact model behind the views
    // Simulator environments: the evaluator's sampled states for the views
    std::shared_ptr<const SampledEvaluator> sampled;
};

// Builds the run's setup from the experiment's environment: prepareCtf for the exact model, or
// for a simulator environment the target (a policy file, or trained for target.spec by the RL learner, seed
// target.learner's seed) and its state sample. `stop` reaches an RL target's training.
RunSetup prepareRun(const Experiment& experiment,
                    const std::optional<std::filesystem::path>& policyOverride = {},
                    std::stop_token stop = {});

} // namespace ltlens::search
