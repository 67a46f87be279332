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
    m_successor.resize(m.next.size());
    for (size_t k = 0; k < m.next.size(); ++k)
        m_successor[k] = m.next[k] < 0 ? m.stateCount : m.next[k];
    m_inStart.assign(static_cast<size_t>(m.stateCount) + 2, 0);
    for (const std::int32_t n : m_successor)
        ++m_inStart[static_cast<size_t>(n) + 1];
    for (size_t n = 1; n < m_inStart.size(); ++n)
        m_inStart[n] += m_inStart[n - 1];
    m_inRow.resize(m.next.size());
    m_inProbability.resize(m.next.size());
    std::vector<std::int64_t> fill(m_inStart.begin(), m_inStart.end() - 1);
    for (size_t row = 0; row + 1 < m.rowStart.size(); ++row)
        for (auto k = m.rowStart[row]; k < m.rowStart[row + 1]; ++k) {
            const auto at = static_cast<size_t>(
                fill[static_cast<size_t>(m_successor[static_cast<size_t>(k)])]++);
            m_inRow[at] = static_cast<std::int64_t>(row);
            m_inProbability[at] = m.probability[static_cast<size_t>(k)];
        }
}

void FiniteProduct::qValues(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                            Eigen::VectorXd& g, Eigen::MatrixXd& q) const
{
    const env::FiniteModel& m = *m_model;
    const int S = m.stateCount, A = m.actionCount;
    g.resize(S + 1);
    for (int s = 0; s < S; ++s) {
        const bool continues = labels.arrival[static_cast<size_t>(s)] == Arrival::Continue &&
                               !m.terminal[static_cast<size_t>(s)];
        g(s) = labels.reward(s) + (continues ? gamma * v(s) : 0.0);
    }
    g(S) = 0.0;
    q.resize(S, A);
    const std::int64_t* rowStart = m.rowStart.data();
    const std::int32_t* successor = m_successor.data();
    const double* probability = m.probability.data();
    const double* worth = g.data();
    double* out = q.data();
    for (std::int64_t s = 0; s < S; ++s)
        for (std::int64_t a = 0; a < A; ++a) {
            const std::int64_t row = s * A + a;
            double sum = 0.0;
            for (std::int64_t k = rowStart[row], end = rowStart[row + 1]; k < end; ++k)
                sum += probability[k] * worth[successor[k]];
            out[a * S + s] = sum;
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
    Eigen::ArrayXd lse, scratch;
    const Operator T = [&](const Eigen::VectorXd& v, Eigen::VectorXd& tv) {
        qValues(labels, config.gamma, v, g, q);
        softBackup(q, config.temperature, tv, nullptr, lse, scratch, config.kernels);
    };
    out.stats = solveFixedPoint(out.values, T, config.solver, stop);
    qValues(labels, config.gamma, out.values, g, q);
    Eigen::VectorXd unused;
    softBackup(q, config.temperature, unused, &out.logPolicy, lse, scratch, config.kernels);
    return out;
}

Eigen::MatrixXd FiniteProduct::evaluatePolicy(const ArrivalLabels& labels,
                                              const Eigen::MatrixXd& policy,
                                              const Eigen::VectorXd& cost, double gamma,
                                              const FixedPointConfig& solver,
                                              FixedPointStats* stats, std::stop_token stop) const
{
    Eigen::VectorXd g;
    const auto backup = [&](const Eigen::VectorXd& v, Eigen::MatrixXd& q) {
        qValues(labels, gamma, v, g, q);
    };
    return evaluatePolicyWith(backup, stateCount(), policy, cost, solver, stats, stop);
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
    // Mass moved to the sink (successor -1) lands in arrived(S).
    Eigen::VectorXd arrived(S + 1);
    // The mass that takes each row this step: d(s) pi(a|s), row s * A + a.
    Eigen::MatrixXd rowMass(A, S);
    if (visits)
        visits->setZero(S);
    const std::int64_t* inStart = m_inStart.data();
    const std::int64_t* inRow = m_inRow.data();
    const double* inProbability = m_inProbability.data();
    for (int t = 0; t < m.horizon; ++t) {
        const double alive = d.sum();
        if (alive < 1e-13)
            break;
        if (visits)
            *visits += d;
        stats.meanLength += alive;
        rowMass = (policy.array().colwise() * d.array()).matrix().transpose();
        const double* taken = rowMass.data();
        for (std::int64_t n = 0; n <= S; ++n) {
            double sum = 0.0;
            for (std::int64_t k = inStart[n], end = inStart[n + 1]; k < end; ++k)
                sum += inProbability[k] * taken[inRow[k]];
            arrived(n) = sum;
        }
        stats.endedProbability += arrived(S);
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
