#pragma once

// The state behind TorchScriptPolicy, shared by the core/policy sources. Private to
// core/policy: it includes LibTorch, which no public header may.
#include "policy_file.h"
#include "weights_policy.h"

#include <torch/script.h>

namespace ltlens::policy {

struct TorchScriptPolicy::Impl {
    torch::jit::Module module;
    std::optional<WeightsPolicy> weights; // set for a weights-only file; `module` is then empty
    bool trusted = true; // false: TorchScript from a file, its forwards run under a budget
    PolicyInfo info;
};

} // namespace ltlens::policy
