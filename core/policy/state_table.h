#pragma once

// Table policies over the states of a finite model: the log-probabilities of every state, read
// by state index. The observation of a finite-MDP file's state is its index; a table trained on
// another finite model (a plugin's) is read by index too, whatever that model's observation.

#include "weights_policy.h"

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace ltlens::policy {

// The weights-only format's model kind "state-table" (docs/policy-files.md).
inline constexpr const char* kStateTableKind = "state-table";

std::shared_ptr<const WeightsModel> parseStateTableModel(const nlohmann::json& model,
                                                         const WeightsTensorReader& tensors,
                                                         const std::string& file);

// Writes `logPolicy` (states x actions) as a table policy for `env`, with `spec` as its spec
// (empty: none). InputError naming the file when it cannot be written.
void saveStateTablePolicy(const std::filesystem::path& file, const std::string& env,
                          const Eigen::MatrixXd& logPolicy, const std::string& spec,
                          TorchScriptPolicy::Format format);

// The number of states of a table policy (its model attribute "states"), nullopt for any other.
std::optional<int> stateTableStates(const TorchScriptPolicy& policy);

// The log-probabilities of a table policy on every state of a model with `states` states and
// `actions` actions. InputError naming the file when the table is for another shape.
Eigen::MatrixXd stateTableLogPolicy(const TorchScriptPolicy& policy, const std::string& env,
                                    int states, int actions);

} // namespace ltlens::policy
