#pragma once

#include "evaluation.h"
#include "experiment/experiment.h"
#include "logic/explanation.h"
#include "sampled_evaluator.h"
#include "state_views.h"
#include "util/errors.h"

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
    // The target's action distributions are uniform in (nearly) every state: wKL is the same for
    // every candidate and cannot rank them. The front ends warn about it (exact models).
    bool uniformTarget = false;
    // The states breakdowns refer to: an exact model's states, or the sampled states.
    std::shared_ptr<const StateViews> views;
    int stateCount = 0;
    // Simulator environments: the evaluator, as the sampled-states evaluator it is.
    std::shared_ptr<const SampledEvaluator> sampled;
};

// Parses a target's spec over the experiment's predicates; a ParseError becomes an InputError
// that starts with `where` (e.g. "exp.json: target.spec" or "p.pt: spec").
logic::Explanation parseTargetSpec(const std::string& spec, const Experiment& experiment,
                                   const std::string& where);

// The error for an experiment that names no target, naming its file.
InputError noTargetError(const Experiment& experiment);

// Builds the run's setup from the experiment's environment: its exact path when it has one
// (ExactHooks::prepare), else the target (a policy file, or trained for target.spec by the RL
// learner, seed target.learner's seed) and its state sample for the rollout evaluator. `stop`
// reaches the model's build and a target's training (Cancelled).
RunSetup prepareRun(const Experiment& experiment,
                    const std::optional<std::filesystem::path>& policyOverride = {},
                    std::stop_token stop = {});

} // namespace ltlens::search
