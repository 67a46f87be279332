#pragma once

#include <string>

namespace ltlens::store {

// One CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break.
std::string csvField(const std::string& s);
// A number with ten significant digits, as every CSV export writes them.
std::string csvNumber(double v);
// A number, or an empty field for NaN (a figure that was not computed).
std::string csvOptional(double v);

} // namespace ltlens::store
