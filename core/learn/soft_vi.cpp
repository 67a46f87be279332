#include "soft_vi.h"

#include <cmath>

namespace ltlens::learn {

double softValue(const double* q, int actions, double temperature)
{
    double m = q[0];
    for (int a = 1; a < actions; ++a)
        m = std::max(m, q[a]);
    double sum = 0.0;
    for (int a = 0; a < actions; ++a)
        sum += std::exp((q[a] - m) / temperature);
    return m + temperature * (std::log(sum) - std::log(static_cast<double>(actions)));
}

Eigen::MatrixXd qValues(const TabularMdp& mdp, const Eigen::VectorXd& v, double gamma)
{
    Eigen::MatrixXd q(mdp.stateCount, mdp.actionCount);
    for (int s = 0; s < mdp.stateCount; ++s)
        for (int a = 0; a < mdp.actionCount; ++a) {
            double sum = 0.0;
            for (const auto& o : mdp.at(s, a))
                sum += o.probability * (o.reward + (o.terminal ? 0.0 : gamma * v(o.next)));
            q(s, a) = sum;
        }
    return q;
}

SoftViSolution solveSoftVi(const TabularMdp& mdp, const SoftViConfig& config, std::stop_token stop)
{
    SoftViSolution out;
    out.values = Eigen::VectorXd::Zero(mdp.stateCount);
    const Operator T = [&](const Eigen::VectorXd& v, Eigen::VectorXd& tv) {
        const Eigen::MatrixXd q = qValues(mdp, v, config.gamma);
        tv.resize(mdp.stateCount);
        Eigen::RowVectorXd row(mdp.actionCount);
        for (int s = 0; s < mdp.stateCount; ++s) {
            row = q.row(s);
            tv(s) = softValue(row.data(), mdp.actionCount, config.temperature);
        }
    };
    out.stats = solveFixedPoint(out.values, T, config.solver, stop);
    const Eigen::MatrixXd q = qValues(mdp, out.values, config.gamma);
    out.logPolicy.resize(mdp.stateCount, mdp.actionCount);
    for (int s = 0; s < mdp.stateCount; ++s) {
        const double m = q.row(s).maxCoeff();
        const double lse = m + config.temperature * std::log(((q.row(s).array() - m) / config.temperature).exp().sum());
        out.logPolicy.row(s) = (q.row(s).array() - lse) / config.temperature;
    }
    return out;
}

double expectedReturn(const TabularMdp& mdp, const Eigen::MatrixXd& logPolicy,
                      const std::vector<std::pair<int, double>>& initial, int horizon)
{
    Eigen::VectorXd d = Eigen::VectorXd::Zero(mdp.stateCount);
    for (const auto& [s, p] : initial)
        d(s) += p;
    double total = 0.0;
    Eigen::VectorXd next(mdp.stateCount);
    for (int t = 0; t < horizon; ++t) {
        next.setZero();
        for (int s = 0; s < mdp.stateCount; ++s) {
            if (d(s) == 0.0)
                continue;
            for (int a = 0; a < mdp.actionCount; ++a) {
                const double mass = d(s) * std::exp(logPolicy(s, a));
                for (const auto& o : mdp.at(s, a)) {
                    total += mass * o.probability * o.reward;
                    if (!o.terminal)
                        next(o.next) += mass * o.probability;
                }
            }
        }
        d.swap(next);
    }
    return total;
}

} // namespace ltlens::learn
