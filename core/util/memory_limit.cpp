#include "memory_limit.h"

#include "errors.h"

#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ltlens {

namespace {

// 0: not set by the front end.
std::atomic<std::uint64_t> g_limit{0};

} // namespace

std::uint64_t parseByteSize(const std::string& text, const std::string& where)
{
    const auto fail = [&]() -> std::uint64_t {
        throw InputError(where + ": '" + text.substr(0, 20) +
                         "' is not a size (bytes with an optional K, M, G or T suffix, e.g. 8G)");
    };
    if (text.empty() || text.size() > 40)
        return fail();
    double value = 0.0;
    const char* first = text.data();
    const char* last = text.data() + text.size();
    auto [end, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || end == first || !std::isfinite(value) || value <= 0.0)
        return fail();
    std::string suffix(end, last);
    if (!suffix.empty() && (suffix.back() == 'B' || suffix.back() == 'b'))
        suffix.pop_back(); // "8GB" and "8G" alike
    if (suffix.size() == 2 && (suffix[1] == 'i' || suffix[1] == 'I'))
        suffix.pop_back(); // "8GiB"
    double scale = 1.0;
    if (suffix.size() == 1) {
        const char* const units = "KMGT";
        const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(suffix[0])));
        for (int k = 0; k < 4; ++k) {
            scale *= 1024.0;
            if (units[k] == u)
                break;
            if (k == 3)
                return fail();
        }
    } else if (!suffix.empty()) {
        return fail();
    }
    const double bytes = value * scale;
    if (bytes < 1.0 || bytes > 1.8e19)
        return fail();
    return static_cast<std::uint64_t>(bytes);
}

std::string formatBytes(double bytes)
{
    const char* const units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    int unit = 0;
    while (bytes >= 1024.0 && unit < 6) {
        bytes /= 1024.0;
        ++unit;
    }
    char buffer[32];
    if (unit == 0 || bytes >= 10.0)
        std::snprintf(buffer, sizeof buffer, "%.0f %s", std::round(bytes), units[unit]);
    else
        std::snprintf(buffer, sizeof buffer, "%.1f %s", bytes, units[unit]);
    return buffer;
}

void setMemoryLimit(std::uint64_t bytes)
{
    g_limit.store(bytes);
}

std::uint64_t memoryLimit()
{
    if (const std::uint64_t set = g_limit.load())
        return set;
    if (const char* env = std::getenv("LTLENS_MEMORY_LIMIT"); env && *env)
        return parseByteSize(env, "LTLENS_MEMORY_LIMIT");
    return kDefaultMemoryLimit;
}

void requireMemory(double bytes, const std::string& where, const std::string& what)
{
    const std::uint64_t limit = memoryLimit();
    if (bytes <= static_cast<double>(limit))
        return;
    throw InputError(where + ": " + what + " needs about " + formatBytes(bytes) +
                     "; the memory limit is " + formatBytes(static_cast<double>(limit)) +
                     " (set LTLENS_MEMORY_LIMIT or --memory-limit)");
}

} // namespace ltlens
