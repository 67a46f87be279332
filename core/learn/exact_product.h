#pragma once

#include "automaton/reward.h"
#include "logic/explanation.h"
#include "soft_vi.h"

#include <Eigen/Core>
#include <cstdint>
#include <mutex>
#include <span>
#include <stop_token>
#include <vector>

namespace ltlens::learn {

// What a candidate's automaton does when the environment arrives in a state: the product MDP
// only ever sits in the automaton's pending state, because reaching goal or trap ends the episode.
enum class Arrival : std::uint8_t { Continue = 0, Goal = 1, Trap = 2 };

struct ArrivalLabels {
    std::vector<Arrival> arrival; // per environment state
    Eigen::VectorXd reward;       // reward paid on arrival (sparse: 0 while continuing)
};

// Statistics of a policy's episodes over the horizon, computed exactly.
struct EpisodeStats {
    double expectedReturn = 0.0; // undiscounted, over at most the horizon's steps
    double goalProbability = 0.0;
    double trapProbability = 0.0;
    // Episodes the environment ended without a goal or a trap (capture-the-flag: blue died).
    double endedProbability = 0.0;
    double meanLength = 0.0;
};

// An enumerated environment with a predicate set, shared read-only by every candidate: the
// predicates' robustness per state, and the product with a candidate's automaton solved and
// rolled out exactly. Capture-the-flag's factored product and the generic finite-model product
// implement it; the exact evaluator works on either.
class ExactProduct {
public:
    virtual ~ExactProduct() = default;
    virtual int stateCount() const = 0;
    virtual int actionCount() const = 0;
    virtual int predicateCount() const = 0;
    // Robustness of every predicate at state s (predicateCount() values).
    virtual const double* robustnessRow(int s) const = 0;
    double robustness(int s, int i) const { return robustnessRow(s)[i]; }

    // What arriving in each state does under the candidate's automaton. Vectorised: the parts'
    // robustness a predicate column at a time; Scalar: automaton::Fspa's step and
    // automaton::transitionReward state by state (the reference; both give the same bits).
    ArrivalLabels label(const logic::Explanation& e, const automaton::RewardConfig& reward,
                        Kernels kernels = Kernels::Vectorised) const;
    // Labels of the bare environment: no automaton, only the environment or the horizon ends an
    // episode.
    ArrivalLabels gameLabels() const;

    // Soft value iteration on the product; `initial` (optional) warm-starts the values.
    virtual SoftViSolution solve(const ArrivalLabels& labels, const SoftViConfig& config,
                                 std::stop_token stop = {},
                                 const Eigen::VectorXd* initial = nullptr) const = 0;
    // Policy evaluation, a linear fixed point: the Q-function of a fixed policy (probabilities,
    // states x actions) on the product,
    //   Q(s,a) = sum_s' p(s'|s,a) [r(s') + gamma [s' continues] V(s')],
    //   V(s)   = sum_a pi(a|s) Q(s,a) - cost(s),
    // with solve()'s arrival rewards. cost (empty: none) is what a visit of s pays out of its
    // value: the regulariser's term for the optimality gap.
    virtual Eigen::MatrixXd
    evaluatePolicy(const ArrivalLabels& labels, const Eigen::MatrixXd& policy,
                   const Eigen::VectorXd& cost, double gamma, const FixedPointConfig& solver,
                   FixedPointStats* stats = nullptr, std::stop_token stop = {}) const = 0;
    // Exact episode statistics of a policy (log-probabilities, states x actions) from the initial
    // distribution over the horizon. visits (optional): the expected visits of each state.
    virtual EpisodeStats episodeStats(const ArrivalLabels& labels, const Eigen::MatrixXd& logPolicy,
                                      Eigen::VectorXd* visits = nullptr) const = 0;
    // The same for several policies given as probabilities (states x actions each); a product
    // may propagate them side by side. visits (optional): the first policy's.
    virtual std::vector<EpisodeStats>
    episodeStatsOf(const ArrivalLabels& labels,
                   std::span<const Eigen::MatrixXd* const> probabilities,
                   Eigen::VectorXd* visits = nullptr) const;

private:
    ArrivalLabels labelOneByOne(const logic::Explanation& e,
                                const automaton::RewardConfig& reward) const;
    // Robustness as states x predicates columns, built on first use.
    const Eigen::ArrayXXd& robustnessColumns() const;
    mutable std::once_flag m_columnsOnce;
    mutable Eigen::ArrayXXd m_columns;
};

// The soft Bellman backup of Q (states x actions, column-major): V = tau log mean_a exp(Q/tau)
// and, when asked, log pi = (Q - tau log sum_a exp(Q/tau)) / tau. `lse` and `scratch` are
// buffers of the caller's (one allocation per solve).
// V(s) = sum_a pi(a|s) Q(s,a) - cost(s): the backup of policy evaluation (cost may be empty).
void policyBackup(const Eigen::MatrixXd& q, const Eigen::MatrixXd& policy,
                  const Eigen::VectorXd& cost, Eigen::VectorXd& v);

// Policy evaluation on a product given its backup, backup(v, q): Q (states x actions) from V.
// Shared by the products, which differ only in the backup.
template <class Backup>
Eigen::MatrixXd evaluatePolicyWith(const Backup& backup, int states, const Eigen::MatrixXd& policy,
                                   const Eigen::VectorXd& cost, const FixedPointConfig& solver,
                                   FixedPointStats* stats, std::stop_token stop)
{
    Eigen::VectorXd v = Eigen::VectorXd::Zero(states);
    Eigen::MatrixXd q;
    const Operator T = [&](const Eigen::VectorXd& x, Eigen::VectorXd& tx) {
        backup(x, q);
        policyBackup(q, policy, cost, tx);
    };
    const auto solved = solveFixedPoint(v, T, solver, stop);
    if (stats)
        *stats = solved;
    backup(v, q);
    return q;
}

void softBackup(const Eigen::MatrixXd& q, double tau, Eigen::VectorXd& v,
                Eigen::MatrixXd* logPolicy, Eigen::ArrayXd& lse, Eigen::ArrayXd& scratch,
                Kernels kernels);

} // namespace ltlens::learn
