#pragma once

#include <optional>
#include <string>

namespace torch::jit {
struct Module;
}

namespace ltlens::policy {

// Walks the graph of `forward`, with every method and submodule it calls inlined, and returns
// a description of the first operation outside the allow-list of pure, deterministic tensor and
// control operations (docs/policy-files.md), or nullopt. Loops are outside it: without them a
// forward runs each of its operations once, so its time is bounded by its size.
std::optional<std::string> forbiddenOperation(const torch::jit::Module& module);

// The allow-list, sorted, for the docs and the tests.
const char* const* allowedOperations(int* count);

} // namespace ltlens::policy
