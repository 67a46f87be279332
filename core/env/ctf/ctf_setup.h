#pragma once

#include "env/ctf/ctf_product.h"
#include "search/exact_evaluator.h"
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
    std::shared_ptr<const ExactEvaluator> evaluator;
    std::optional<logic::Explanation> targetSpec;
    std::string targetDescription; // where the target came from, for reports
    double setupSeconds = 0.0;
    // The target's action distributions are uniform in (nearly) every state: wKL is the same
    // for every candidate and cannot rank them. The front ends warn about it.
    bool uniformTarget = false;
};

// The exact capture-the-flag model of a map with `freeCells` free cells (2 F^2 states), its
// product with `predicates` predicates, the target's table and one candidate's soft value
// iteration with Anderson memory `andersonMemory`.
double ctfModelBytes(int freeCells, int predicates, int andersonMemory);

// InputError over the memory limit for the run of `experiment` on `map`: the model and the
// learners (search/memory_estimate.h).
void requireCtfRunMemory(const Experiment& experiment, const env::ctf::Map& map);

// The map of the experiment, checked against the memory limit (search/memory_estimate.h), and
// its exact model; `stop` is checked between the phases (Cancelled).
std::shared_ptr<const env::ctf::CtfModel> loadCtfModel(const Experiment& experiment,
                                                       std::stop_token stop = {});

// policyOverride replaces the experiment's target (the CLI's --policy). A spec target is trained
// with target.learner (default: the experiment's learner); `stop` reaches the model's build and
// the target's training (Cancelled).
CtfSetup prepareCtf(const Experiment& experiment,
                    const std::optional<std::filesystem::path>& policyOverride = {},
                    std::stop_token stop = {});

} // namespace ltlens::search
