#include "gaussian_kl.h"

#include <cmath>
#include <stdexcept>

namespace ltlens::learn {

double gaussianKlPerDimension(std::span<const double> meanP, std::span<const double> logStdP,
                              std::span<const double> meanQ, std::span<const double> logStdQ)
{
    const size_t d = meanP.size();
    if (d == 0 || logStdP.size() != d || meanQ.size() != d || logStdQ.size() != d)
        throw std::invalid_argument("gaussianKlPerDimension: spans of different or zero size");
    double sum = 0.0;
    for (size_t j = 0; j < d; ++j) {
        // In log space, so that very small or large stds stay exact.
        const double ratio = std::exp(2.0 * (logStdP[j] - logStdQ[j])); // s_p^2 / s_q^2
        const double diff = meanP[j] - meanQ[j];
        const double scaled = diff * diff * std::exp(-2.0 * logStdQ[j]); // diff^2 / s_q^2
        sum += (logStdQ[j] - logStdP[j]) + 0.5 * (ratio + scaled) - 0.5;
    }
    return sum / static_cast<double>(d);
}

} // namespace ltlens::learn
