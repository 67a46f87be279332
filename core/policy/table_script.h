#pragma once

#include "policy_file.h"

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace ltlens::policy {

// Log-probabilities below this are written as it: float32 keeps them, and exp() of it is 0.
inline constexpr double kTableLogFloor = -80.0;

// An exact table policy as a TorchScript module that Python's torch.jit.load reads too: the
// buffer `logits` (states x actions, floored at kTableLogFloor), the environment's index buffers
// and integer attributes, the policy attributes of `info`, and a forward method, written by the
// environment, that decodes its observation to a state and returns that state's row.
struct TableScript {
    std::string moduleName;
    PolicyInfo info; // env, obs_dim, action_dim and spec; the actions are discrete
    Eigen::MatrixXd logPolicy;
    std::vector<std::pair<std::string, std::vector<std::int64_t>>> indexBuffers;
    std::vector<std::pair<std::string, std::int64_t>> intAttributes;
    std::string forward; // "def forward(self, obs: Tensor) -> Tensor: ..."
};

// InputError naming the file when it cannot be written.
void saveTableScript(const std::filesystem::path& file, const TableScript& table);

} // namespace ltlens::policy
