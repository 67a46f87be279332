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
};

env::ctf::Rules ctfRules(const EnvironmentConfig& config);

// Parses a target's spec over the experiment's predicates; a ParseError becomes an InputError
// that starts with `where` (e.g. "exp.json: target.spec" or "p.pt: spec").
logic::Explanation parseTargetSpec(const std::string& spec, const Experiment& experiment,
                                   const std::string& where);

// policyOverride replaces the experiment's target (the CLI's --policy). A spec target is trained
// with target.learner (default: the experiment's learner); `stop` reaches an RL target's training
// (Cancelled), a soft-VI target takes seconds and is not interrupted.
CtfSetup prepareCtf(const Experiment& experiment,
                    const std::optional<std::filesystem::path>& policyOverride = {},
                    std::stop_token stop = {});

} // namespace ltlens::search
