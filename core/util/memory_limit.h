#pragma once

#include <cstdint>
#include <string>

namespace ltlens {

// The memory a run may plan for: set by the front end (--memory-limit), else the environment
// variable LTLENS_MEMORY_LIMIT, else kDefaultMemoryLimit. Estimates are compared with it before
// a model or network is allocated, so that a too-large input is refused with one line instead
// of failing with bad_alloc or being killed by the system.
inline constexpr std::uint64_t kDefaultMemoryLimit = std::uint64_t(8) << 30;
std::uint64_t memoryLimit(); // InputError when LTLENS_MEMORY_LIMIT is not a size
void setMemoryLimit(std::uint64_t bytes);

// "512", "64K", "1.5G": bytes with an optional K, M, G or T suffix (powers of 1024).
// InputError starting with `where` when the text is not such a size.
std::uint64_t parseByteSize(const std::string& text, const std::string& where);
// "61 GiB", "1.5 MiB", "800 B": two significant figures at most.
std::string formatBytes(double bytes);

// Throws InputError "<where>: <what> needs about <n>; the memory limit is <m> (set
// LTLENS_MEMORY_LIMIT or --memory-limit)" when bytes exceeds memoryLimit().
void requireMemory(double bytes, const std::string& where, const std::string& what);

} // namespace ltlens
