#pragma once

#include <cstdint>
#include <string_view>

namespace ltlens::exec {

// A job's seed depends only on the experiment seed and the job's key (e.g. the canonical key of a
// candidate), never on which thread or in which order it runs.
std::uint64_t deriveSeed(std::uint64_t experimentSeed, std::string_view jobKey);

// SplitMix64 finaliser: a good 64-bit mix, also used to seed generators.
std::uint64_t mix64(std::uint64_t x);

} // namespace ltlens::exec
