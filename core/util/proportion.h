#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

namespace ltlens {

// The Wilson score interval of a proportion p observed in n trials (z = 1.96: 95%). Unlike
// p +- z * se it stays inside [0, 1] and is not empty at p = 0 or 1, where fidelity figures of
// well-trained policies often sit.
inline std::pair<double, double> wilsonInterval(double p, int n, double z = 1.96)
{
    if (n <= 0)
        return {0.0, 1.0};
    const double nn = static_cast<double>(n);
    const double z2 = z * z;
    const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
    const double half = z * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn)) / (1.0 + z2 / nn);
    return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

} // namespace ltlens
