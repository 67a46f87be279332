#include "replicate_statistics.h"

#include <cmath>

namespace ltlens::search {

namespace {

// The continued fraction of the regularised incomplete beta function (modified Lentz), which
// converges fast for x < (a + 1) / (a + b + 2).
double betaContinuedFraction(double a, double b, double x)
{
    constexpr double kTiny = 1e-300;
    constexpr double kEpsilon = 1e-15;
    double c = 1.0;
    double d = 1.0 - (a + b) * x / (a + 1.0);
    d = 1.0 / (std::abs(d) < kTiny ? kTiny : d);
    double f = d;
    for (int m = 1; m <= 500; ++m) {
        const double m2 = 2.0 * m;
        const double even = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
        d = 1.0 + even * d;
        c = 1.0 + even / c;
        d = 1.0 / (std::abs(d) < kTiny ? kTiny : d);
        c = std::abs(c) < kTiny ? kTiny : c;
        f *= d * c;
        const double odd = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
        d = 1.0 + odd * d;
        c = 1.0 + odd / c;
        d = 1.0 / (std::abs(d) < kTiny ? kTiny : d);
        c = std::abs(c) < kTiny ? kTiny : c;
        const double step = d * c;
        f *= step;
        if (std::abs(step - 1.0) < kEpsilon)
            break;
    }
    return f;
}

// I_x(a, b).
double regularisedBeta(double a, double b, double x)
{
    if (x <= 0.0)
        return 0.0;
    if (x >= 1.0)
        return 1.0;
    const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                  a * std::log(x) + b * std::log1p(-x));
    if (x < (a + 1.0) / (a + b + 2.0))
        return front * betaContinuedFraction(a, b, x) / a;
    return 1.0 - front * betaContinuedFraction(b, a, 1.0 - x) / b;
}

} // namespace

ReplicateSummary replicateSummary(const CandidateEvaluation& e)
{
    ReplicateSummary s;
    if (e.replicateWkl.size() < 2) {
        s.mean = e.rankedScore();
        return s;
    }
    s.count = static_cast<int>(e.replicateWkl.size());
    double sum = 0.0;
    for (double w : e.replicateWkl)
        sum += w;
    s.mean = sum / s.count;
    double squares = 0.0;
    for (double w : e.replicateWkl)
        squares += (w - s.mean) * (w - s.mean);
    s.standardError = std::sqrt(squares / (s.count - 1) / s.count);
    return s;
}

double studentUpperTail(double t, double dof)
{
    const double tail = 0.5 * regularisedBeta(0.5 * dof, 0.5, dof / (dof + t * t));
    return t >= 0.0 ? tail : 1.0 - tail;
}

double welchWorseP(const ReplicateSummary& a, const ReplicateSummary& b)
{
    const double va = a.standardError * a.standardError;
    const double vb = b.standardError * b.standardError;
    const double spread = va + vb;
    if (!(spread > 0.0))
        return b.mean > a.mean ? 0.0 : 1.0;
    const double t = (b.mean - a.mean) / std::sqrt(spread);
    const double dof = spread * spread / (va * va / (a.count - 1) + vb * vb / (b.count - 1));
    return studentUpperTail(t, dof);
}

} // namespace ltlens::search
