#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ltlens::policy {

// LibTorch's unpickler allocates whatever a length field of a pickle claims before it checks
// that the bytes exist: a damaged 4 kB policy file made it fill 4 GB and take 16 s before
// failing (found by tests/fuzz/fuzz_policy). This scan walks the pickle's opcodes and reports
// the first length that runs past the end of the record. Opcodes it does not know end the scan
// without a verdict, so a valid file is never refused by it.
// Returns a description of the problem, or nullopt.
std::optional<std::string> pickleLengthProblem(std::string_view pickle);

} // namespace ltlens::policy
