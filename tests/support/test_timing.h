#pragma once
// Sanitizer builds run the code many times slower. Their test presets set LTLENS_TEST_SLOWDOWN,
// and tests stretch their waits by it; checks of speed itself are skipped there, because they
// would measure the sanitizer, not ltlens.
#include <cstdlib>

namespace ltlens::testing {

inline int slowdown()
{
    const char* v = std::getenv("LTLENS_TEST_SLOWDOWN");
    const int n = v ? std::atoi(v) : 1;
    return n > 1 ? n : 1;
}

inline int scaledMs(int ms)
{
    return ms * slowdown();
}

} // namespace ltlens::testing
