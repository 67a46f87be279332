#include "csv.h"

#include <cmath>

#include <cstdio>

namespace ltlens::store {

std::string csvField(const std::string& s)
{
    if (s.find_first_of(",\"\n\r") == std::string::npos)
        return s;
    std::string out = "\"";
    for (char c : s)
        out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string csvNumber(double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

std::string csvOptional(double v)
{
    return std::isnan(v) ? std::string() : csvNumber(v);
}

} // namespace ltlens::store
