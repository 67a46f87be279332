#pragma once

#include "env/ctf/ctf_model.h"
#include "policy/policy_file.h"
#include "policy/weights_policy.h"

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>

namespace ltlens::policy {

// Writes an exact tabular capture-the-flag policy: the log-probabilities of every state. Its
// model decodes the observation to a state and returns that state's row (in TorchScript, a
// module Python's torch.jit.load reads too).
void saveCtfTablePolicy(const std::filesystem::path& file, const env::ctf::CtfModel& model,
                        const Eigen::MatrixXd& logPolicy, const std::string& spec,
                        TorchScriptPolicy::Format format = TorchScriptPolicy::Format::WeightsOnly);

// Log-probabilities of a policy file on every state of the capture-the-flag model. A table
// policy made for another board is refused.
Eigen::MatrixXd ctfLogPolicy(const TorchScriptPolicy& policy, const env::ctf::CtfModel& model);

// The weights-only format's "ctf-table" model: logits [2 * cells^2, 5] and the cell index of
// every board position (int32 [rows * cols]).
std::shared_ptr<const WeightsModel> parseCtfTableModel(const nlohmann::json& model,
                                                       const WeightsTensorReader& tensors,
                                                       const std::string& file);

} // namespace ltlens::policy
