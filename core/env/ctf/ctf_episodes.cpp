// Exact episode statistics on capture-the-flag's factored product: a policy's state distribution
// propagated step by step. Several policies go one after another: side by side in lanes of four
// they took 5% longer (12.7 against 12.0 ms per candidate), the propagation being bound by memory
// traffic, not by arithmetic.
#include "env/ctf/ctf_product.h"
#include "learn/soft_kernels.h"

#include <algorithm>
#include <optional>

namespace ltlens::learn {

using env::ctf::kActionCount;

namespace {

// out[c * n + r] = in[r * n + c] for an n x n block.
void transpose(const double* __restrict in, double* __restrict out, int n)
{
    constexpr int kTile = 16;
    for (int r0 = 0; r0 < n; r0 += kTile)
        for (int c0 = 0; c0 < n; c0 += kTile)
            for (int r = r0; r < std::min(n, r0 + kTile); ++r)
                for (int c = c0; c < std::min(n, c0 + kTile); ++c)
                    out[c * n + r] = in[r * n + c];
}

} // namespace

void CtfProduct::propagate(const ArrivalLabels& labels, const Eigen::MatrixXd& probability,
                           Eigen::VectorXd* visits, EpisodeStats& stats) const
{
    const int F = m_cells;
    const int FF = F * F;
    const int S = stateCount();
    Eigen::VectorXd continues(S), goal(S), trap(S);
    for (int s = 0; s < S; ++s) {
        const Arrival kind = labels.arrival[static_cast<size_t>(s)];
        continues(s) = kind == Arrival::Continue ? 1.0 : 0.0;
        goal(s) = kind == Arrival::Goal ? 1.0 : 0.0;
        trap(s) = kind == Arrival::Trap ? 1.0 : 0.0;
    }
    // A policy that is one number everywhere (the uniform policy of the fidelity figures) is not
    // read per step: the propagation is bound by memory traffic, and the table is most of it.
    std::optional<double> constant;
    if (probability.size() && (probability.array() == probability(0, 0)).all())
        constant = probability(0, 0);
    Eigen::VectorXd d = Eigen::VectorXd::Zero(S), moved(S), arrived(S);
    Eigen::VectorXd movedT(FF), arrivedT(FF), caughtT(FF); // red's cell outer
    for (const auto& [s, p] : m_model.initialDistribution())
        d(s) += p;
    // Sums in locals: through the reference they would be stored and reloaded every state.
    double returnSum = 0.0, goalSum = 0.0, trapSum = 0.0, endedSum = 0.0, lengthSum = 0.0;
    if (visits)
        visits->setZero(S);
    const int horizon = m_model.rules().maxSteps;
    for (int t = 0; t < horizon; ++t) {
        const double alive = d.sum();
        if (alive < 1e-13)
            break;
        if (visits)
            *visits += d;
        lengthSum += alive;
        // Blue moves (scatter); red stays put in this intermediate array. Blue's cell outermost,
        // so that its row of d and the rows it moves to stay in the first-level cache.
        moved.setZero();
        for (int half = 0; half < 2; ++half)
            for (int b = 0; b < F; ++b) {
                const int from = half * FF + b * F;
                const double* __restrict db = d.data() + from;
                for (int a = 0; a < kActionCount; ++a) {
                    const int nb = m_blueMove[static_cast<size_t>(b * kActionCount + a)];
                    double* __restrict to = moved.data() + half * FF + nb * F;
                    if (constant) {
                        for (int r = 0; r < F; ++r)
                            to[r] += db[r] * *constant;
                        continue;
                    }
                    const double* __restrict pa = probability.col(a).data() + from;
                    for (int r = 0; r < F; ++r)
                        to[r] += db[r] * pa[r];
                }
            }
        // Red moves when alive, then battles. Red's cell is the inner index of a state, so the
        // alive half is transposed first (red's cell outer): each red move is then one vector
        // operation over all of blue's cells, where a gather per cell ran a scalar loop.
        transpose(moved.data(), movedT.data(), F);
        arrivedT.setZero();
        for (int nr = 0; nr < F; ++nr) {
            double* __restrict into = arrivedT.data() + nr * F;
            for (int k = m_redInStart[static_cast<size_t>(nr)];
                 k < m_redInStart[static_cast<size_t>(nr) + 1]; ++k) {
                const double p = m_redInP[static_cast<size_t>(k)];
                const double* __restrict from =
                    movedT.data() + m_redInFrom[static_cast<size_t>(k)] * F;
                for (int b = 0; b < F; ++b)
                    into[b] += p * from[b];
            }
        }
        endedSum += arrivedT.dot(m_blueCaughtT);
        caughtT = arrivedT.cwiseProduct(m_redCaughtT);
        arrivedT.array() *= m_redAliveT.array();
        transpose(arrivedT.data(), arrived.data(), F);
        transpose(caughtT.data(), moved.data(), F); // moved's alive half is spent: reused
        arrived.tail(FF) = moved.tail(FF) + moved.head(FF);
        // Eigen's dot products keep several partial sums, so these run at vector speed.
        returnSum += arrived.dot(labels.reward);
        goalSum += arrived.dot(goal);
        trapSum += arrived.dot(trap);
        d = arrived.cwiseProduct(continues);
    }
    stats = EpisodeStats{.expectedReturn = returnSum,
                         .goalProbability = goalSum,
                         .trapProbability = trapSum,
                         .endedProbability = endedSum,
                         .meanLength = lengthSum};
}

std::vector<EpisodeStats>
CtfProduct::episodeStatsOf(const ArrivalLabels& labels,
                           std::span<const Eigen::MatrixXd* const> probabilities,
                           Eigen::VectorXd* visits) const
{
    std::vector<EpisodeStats> out(probabilities.size());
    for (size_t k = 0; k < probabilities.size(); ++k)
        propagate(labels, *probabilities[k], k == 0 ? visits : nullptr, out[k]);
    return out;
}

EpisodeStats CtfProduct::episodeStats(const ArrivalLabels& labels, const Eigen::MatrixXd& logPolicy,
                                      Eigen::VectorXd* visits) const
{
    Eigen::MatrixXd policy(logPolicy.rows(), logPolicy.cols());
    expArray(logPolicy.data(), policy.data(), logPolicy.size(), Kernels::Vectorised);
    const Eigen::MatrixXd* one[] = {&policy};
    return episodeStatsOf(labels, one, visits).front();
}

} // namespace ltlens::learn
