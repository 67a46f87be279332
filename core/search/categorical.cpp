#include "categorical.h"

#include <algorithm>
#include <cmath>

namespace ltlens::search {

double entropyOfRow(const Eigen::MatrixXd& logProbs, Eigen::Index s)
{
    double h = 0.0;
    for (Eigen::Index a = 0; a < logProbs.cols(); ++a) {
        const double lp = std::max(logProbs(s, a), kLogFloor);
        h -= std::exp(lp) * lp;
    }
    return h;
}

double categoricalKl(const Eigen::MatrixXd& lp, const Eigen::MatrixXd& lq, Eigen::Index s)
{
    double kl = 0.0;
    for (Eigen::Index a = 0; a < lp.cols(); ++a) {
        const double x = std::max(lp(s, a), kLogFloor);
        const double y = std::max(lq(s, a), kLogFloor);
        kl += std::exp(x) * (x - y);
    }
    return std::max(kl, 0.0);
}

} // namespace ltlens::search
