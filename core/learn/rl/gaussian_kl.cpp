#include "gaussian_kl.h"

#include <algorithm>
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

namespace {

constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;

// log(P(Z > z)) = log(erfc(z / sqrt 2) / 2) for a standard normal Z, accurate in both tails.
double logUpperTail(double z)
{
    if (z < 25.0)
        return std::log(0.5 * std::erfc(z * kInvSqrt2));
    // Mills ratio: P(Z > z) ~ phi(z) / z (1 - 1/z^2 + 3/z^4).
    const double z2 = z * z;
    return -0.5 * z2 - std::log(z) + std::log(kInvSqrt2Pi) +
           std::log1p(-1.0 / z2 + 3.0 / (z2 * z2));
}

double phi(double z)
{
    return kInvSqrt2Pi * std::exp(-0.5 * z * z);
}

// One dimension of the clipped-Gaussian KL D(p || q).
double clippedKl1(double mp, double lsp, double mq, double lsq, double lo, double hi)
{
    const double sp = std::exp(lsp), sq = std::exp(lsq);
    const double ap = (lo - mp) / sp, bp = (hi - mp) / sp;
    const double aq = (lo - mq) / sq, bq = (hi - mq) / sq;
    // Atoms: P(x <= lo) = P(Z > -a), P(x >= hi) = P(Z > b).
    const double logLowP = logUpperTail(-ap), logHighP = logUpperTail(bp);
    const double logLowQ = logUpperTail(-aq), logHighQ = logUpperTail(bq);
    double kl = 0.0;
    const double lowP = std::exp(logLowP), highP = std::exp(logHighP);
    if (lowP > 0.0)
        kl += lowP * (logLowP - logLowQ);
    if (highP > 0.0)
        kl += highP * (logHighP - logHighQ);
    // Interior: E_p[(c0 + c1 x + c2 x^2) 1{lo < x < hi}] with the truncated moments of p.
    const double mass = std::max(0.0, 1.0 - lowP - highP);
    if (mass > 0.0) {
        const double fa = phi(ap), fb = phi(bp);
        const double m0 = mass;
        const double m1 = mp * mass + sp * (fa - fb);
        const double m2 =
            mp * mp * mass + 2.0 * mp * sp * (fa - fb) + sp * sp * (mass + ap * fa - bp * fb);
        const double ip = 1.0 / (sp * sp), iq = 1.0 / (sq * sq);
        const double c2 = 0.5 * (iq - ip);
        const double c1 = mp * ip - mq * iq;
        const double c0 = (lsq - lsp) - 0.5 * mp * mp * ip + 0.5 * mq * mq * iq;
        kl += c0 * m0 + c1 * m1 + c2 * m2;
    }
    return std::max(0.0, kl); // rounding can leave a tiny negative for equal distributions
}

} // namespace

double clippedGaussianKlPerDimension(std::span<const double> meanP, std::span<const double> logStdP,
                                     std::span<const double> meanQ, std::span<const double> logStdQ,
                                     double lo, double hi)
{
    const size_t d = meanP.size();
    if (d == 0 || logStdP.size() != d || meanQ.size() != d || logStdQ.size() != d)
        throw std::invalid_argument(
            "clippedGaussianKlPerDimension: spans of different or zero size");
    if (!(lo < hi))
        throw std::invalid_argument("clippedGaussianKlPerDimension: empty action interval");
    double sum = 0.0;
    for (size_t j = 0; j < d; ++j)
        sum += clippedKl1(meanP[j], logStdP[j], meanQ[j], logStdQ[j], lo, hi);
    return sum / static_cast<double>(d);
}

} // namespace ltlens::learn
