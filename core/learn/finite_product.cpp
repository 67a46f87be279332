#include "finite_product.h"

#include "fixed_point.h"
#include "util/errors.h"

#include <algorithm>

namespace ltlens::learn {

FiniteProduct::FiniteProduct(std::shared_ptr<const env::FiniteModel> model,
                             const std::vector<std::string>& featureNames,
                             const logic::PredicateSet& predicates)
    : m_model(std::move(model))
    , m_predicateCount(predicates.size())
{
    const env::FiniteModel& m = *m_model;
    std::vector<int> column;
    for (int i = 0; i < predicates.size(); ++i) {
        const auto& p = predicates[i];
        const auto it = std::find(featureNames.begin(), featureNames.end(), p.feature);
        if (it == featureNames.end() || it - featureNames.begin() >= m.featureCount)
            throw InputError("predicate '" + p.name + "': unknown feature '" + p.feature +
                             "' for the finite model");
        column.push_back(static_cast<int>(it - featureNames.begin()));
    }
    m_rho.resize(static_cast<size_t>(m.stateCount) * static_cast<size_t>(m_predicateCount));
    for (int s = 0; s < m.stateCount; ++s)
        for (int i = 0; i < m_predicateCount; ++i)
            m_rho[static_cast<size_t>(s) * static_cast<size_t>(m_predicateCount) +
                  static_cast<size_t>(i)] =
                predicates[i].robustness(m.feature(s, column[static_cast<size_t>(i)]));
}

void FiniteProduct::qValues(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                            Eigen::VectorXd& g, Eigen::MatrixXd& q) const
{
    const env::FiniteModel& m = *m_model;
    const int S = m.stateCount, A = m.actionCount;
    g.resize(S);
    for (int s = 0; s < S; ++s) {
        const bool continues = labels.arrival[static_cast<size_t>(s)] == Arrival::Continue &&
                               !m.terminal[static_cast<size_t>(s)];
        g(s) = labels.reward(s) + (continues ? gamma * v(s) : 0.0);
    }
    q.resize(S, A);
    for (int s = 0; s < S; ++s)
        for (int a = 0; a < A; ++a) {
            const auto row = static_cast<size_t>(s) * static_cast<size_t>(A) +
                             static_cast<size_t>(a);
            double sum = 0.0;
            for (auto k = m.rowStart[row]; k < m.rowStart[row + 1]; ++k) {
                const auto next = m.next[static_cast<size_t>(k)];
                if (next >= 0)
                    sum += m.probability[static_cast<size_t>(k)] * g(next);
            }
            q(s, a) = sum;
        }
}

SoftViSolution FiniteProduct::solve(const ArrivalLabels& labels, const SoftViConfig& config,
                                    std::stop_token stop, const Eigen::VectorXd* initial) const
{
    SoftViSolution out;
    out.values =
        initial && initial->size() == stateCount() ? *initial : Eigen::VectorXd::Zero(stateCount());
    Eigen::MatrixXd q;
    Eigen::VectorXd g;
    Eigen::ArrayXd maxQ, sumExp;
    const Operator T = [&](const Eigen::VectorXd& v, Eigen::VectorXd& tv) {
        qValues(labels, config.gamma, v, g, q);
        softBackup(q, config.temperature, tv, nullptr, maxQ, sumExp);
    };
    out.stats = solveFixedPoint(out.values, T, config.solver, stop);
    qValues(labels, config.gamma, out.values, g, q);
    Eigen::VectorXd unused;
    softBackup(q, config.temperature, unused, &out.logPolicy, maxQ, sumExp);
    return out;
}

EpisodeStats FiniteProduct::episodeStats(const ArrivalLabels& labels,
                                         const Eigen::MatrixXd& logPolicy,
                                         Eigen::VectorXd* visits) const
{
    const env::FiniteModel& m = *m_model;
    const int S = m.stateCount, A = m.actionCount;
    const Eigen::MatrixXd policy = logPolicy.array().exp().matrix();
    Eigen::VectorXd d = Eigen::VectorXd::Zero(S);
    for (const auto& [s, p] : m.initial)
        d(s) += p;
    EpisodeStats stats;
    Eigen::VectorXd arrived(S);
    if (visits)
        visits->setZero(S);
    for (int t = 0; t < m.horizon; ++t) {
        const double alive = d.sum();
        if (alive < 1e-13)
            break;
        if (visits)
            *visits += d;
        stats.meanLength += alive;
        arrived.setZero();
        for (int s = 0; s < S; ++s) {
            if (d(s) == 0.0)
                continue;
            for (int a = 0; a < A; ++a) {
                const double mass = d(s) * policy(s, a);
                const auto row = static_cast<size_t>(s) * static_cast<size_t>(A) +
                                 static_cast<size_t>(a);
                for (auto k = m.rowStart[row]; k < m.rowStart[row + 1]; ++k) {
                    const double moved = mass * m.probability[static_cast<size_t>(k)];
                    const auto next = m.next[static_cast<size_t>(k)];
                    if (next < 0)
                        stats.endedProbability += moved;
                    else
                        arrived(next) += moved;
                }
            }
        }
        for (int s = 0; s < S; ++s) {
            const double mass = arrived(s);
            d(s) = 0.0;
            if (mass == 0.0)
                continue;
            stats.expectedReturn += mass * labels.reward(s);
            const Arrival kind = labels.arrival[static_cast<size_t>(s)];
            if (kind == Arrival::Goal)
                stats.goalProbability += mass;
            else if (kind == Arrival::Trap)
                stats.trapProbability += mass;
            else if (m.terminal[static_cast<size_t>(s)])
                stats.endedProbability += mass;
            else
                d(s) = mass;
        }
    }
    return stats;
}

} // namespace ltlens::learn
