#include "seeding.h"

namespace ltlens::exec {

std::uint64_t mix64(std::uint64_t x)
{
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}

std::uint64_t deriveSeed(std::uint64_t experimentSeed, std::string_view jobKey)
{
    // FNV-1a over the key, then mixed with the experiment seed.
    std::uint64_t h = 0xCBF29CE484222325ULL;
    for (char c : jobKey) {
        h ^= static_cast<unsigned char>(c);
        h *= 0x100000001B3ULL;
    }
    return mix64(mix64(experimentSeed) ^ h);
}

} // namespace ltlens::exec
