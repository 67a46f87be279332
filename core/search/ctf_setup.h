#pragma once

#include "ctf_evaluator.h"
#include "env/ctf/ctf_model.h"
#include "experiment/experiment.h"

#include <filesystem>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>

namespace ltlens::search {

// Everything a capture-the-flag run needs, built once from an experiment: the exact model, the
// candidate-independent product arrays, the target's action distributions and the evaluator.
struct CtfSetup {
    std::shared_ptr<const env::ctf::CtfModel> model;
    std::shared_ptr<const learn::CtfProduct> product;
    std::shared_ptr<const CtfEvaluator> evaluator;
    std::optional<logic::Explanation> targetSpec;
    std::string targetDescription; // where the target came from, for reports
    double setupSeconds = 0.0;
    // The target's action distributions are uniform in (nearly) every state: wKL is the same
    // for every candidate and cannot rank them. The front ends warn about it.
    bool uniformTarget = false;
};

env::ctf::Rules ctfRules(const EnvironmentConfig& config);

// Parses a target's spec over the experiment's predicates; a ParseError becomes an InputError
// that starts with `where` (e.g. "exp.json: target.spec" or "p.pt: spec").
logic::Explanation parseTargetSpec(const std::string& spec, const Experiment& experiment,
                                   const std::string& where);

// The map of the experiment, checked against the memory limit (search/memory_estimate.h), and
// its exact model; `stop` is checked between the phases (Cancelled).
std::shared_ptr<const env::ctf::CtfModel> loadCtfModel(const Experiment& experiment,
                                                       std::stop_token stop = {});

// True when at least 99% of the rows of a log-policy (states x actions) are uniform (every
// log-probability within 1e-4 of -log(actions)).
bool isUniformPolicy(const Eigen::MatrixXd& logPolicy);

// policyOverride replaces the experiment's target (the CLI's --policy). A spec target is trained
// with target.learner (default: the experiment's learner); `stop` reaches the model's build and
// the target's training (Cancelled).
CtfSetup prepareCtf(const Experiment& experiment,
                    const std::optional<std::filesystem::path>& policyOverride = {},
                    std::stop_token stop = {});

} // namespace ltlens::search
