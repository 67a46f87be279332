#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace ltlens {

// SHA-256 (FIPS 180-4) of bytes or of a file's contents, as 64 lower-case hex digits. The run
// store keys evaluations by it: a changed map, policy file or setting gives a new key.
std::string sha256Hex(std::string_view bytes);
// InputError naming the file when it cannot be read.
std::string sha256OfFile(const std::filesystem::path& file);

} // namespace ltlens
