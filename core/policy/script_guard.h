#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace ltlens::policy {

// A TorchScript file carries Python source (its code/ records) that LibTorch compiles while it
// loads the file, and a class's __setstate__ even runs then. These checks run on that source
// before LibTorch sees it; each returns a description of the problem, or nullopt.

// Limits of one file's source, chosen far above what torch.jit.save writes for real policies
// (an MLP's forward is a few lines of a few operators) and far below what overflows LibTorch's
// recursive compiler (code nested 100,000 deep crashed it).
struct ScriptSourceLimits {
    std::size_t maxTotalBytes = 4u << 20; // all code records together
    int maxBracketDepth = 64;             // ( [ { nested
    int maxOperatorsPerStatement = 1000;  // operators in one logical line (a chain a+a+...)
    int maxIndentColumns = 256;           // leading whitespace of a line
};

// `name` is the record's name inside the archive, for the message.
std::optional<std::string> scriptSourceProblem(std::string_view name, std::string_view source,
                                               const ScriptSourceLimits& limits = {});

} // namespace ltlens::policy
