#pragma once

#include "automaton/reward.h"
#include "env/ctf/ctf_model.h"
#include "learn/exact_product.h"
#include "learn/fixed_point.h"
#include "learn/soft_vi.h"
#include "logic/explanation.h"
#include "logic/predicate.h"

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <stop_token>
#include <vector>

namespace ltlens::learn {

// Capture-the-flag with a predicate set: everything a candidate does not change, built once and
// shared read-only by all candidates (the red kernel in sparse form, blue's moves, battles,
// predicate robustness per state).
class CtfProduct final : public ExactProduct {
public:
    // InputError when a predicate names a feature the environment does not have.
    // Cancelled when `stop` is requested while the per-state robustness is computed.
    CtfProduct(const env::ctf::CtfModel& model, const logic::PredicateSet& predicates,
               std::stop_token stop = {});

    const env::ctf::CtfModel& model() const { return m_model; }
    int stateCount() const override { return m_model.stateCount(); }
    int actionCount() const override { return env::ctf::kActionCount; }
    int cellCount() const { return m_cells; }
    int predicateCount() const override { return m_predicateCount; }
    // Robustness of every predicate at state s (threshold - feature).
    const double* robustnessRow(int s) const override
    {
        return &m_rho[static_cast<size_t>(s * m_predicateCount)];
    }

    // Buffers of one solve, allocated once: vectors of this size come from mmap, and fresh
    // pages on every sweep cost more than the sweep itself.
    struct Workspace {
        Eigen::VectorXd arrivalValue;  // g(s'), states
        Eigen::VectorXd afterBattle;   // h(b', r'), cells^2
        Eigen::VectorXd afterRedMoves; // H(b', r), cells^2
        Eigen::ArrayXd lse, scratch;   // states
    };

    // One soft Bellman backup: Q (states x 5, column per action) from V.
    void qValues(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                 Eigen::MatrixXd& q) const;
    void qValues(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                 Eigen::MatrixXd& q, Workspace& work) const;
    // The soft backup V -> T(V) of solve(), without assembling Q.
    void softBackupInPlace(const ArrivalLabels& labels, const SoftViConfig& config,
                           const Eigen::VectorXd& v, Eigen::VectorXd& tv, Workspace& work) const;

    // Soft value iteration on the product; returns V and log pi.
    // `initial` (optional) warm-starts the values.
    SoftViSolution solve(const ArrivalLabels& labels, const SoftViConfig& config,
                         std::stop_token stop = {},
                         const Eigen::VectorXd* initial = nullptr) const override;

    // Exact episode statistics of a policy (log-probabilities, states x 5) from the initial
    // distribution, over the model's horizon. Stops early once the remaining mass is negligible.
    // visits (optional): expected number of visits of each state before the episode ends.
    Eigen::MatrixXd evaluatePolicy(const ArrivalLabels& labels, const Eigen::MatrixXd& policy,
                                   const Eigen::VectorXd& cost, double gamma,
                                   const FixedPointConfig& solver, FixedPointStats* stats = nullptr,
                                   std::stop_token stop = {}) const override;
    EpisodeStats episodeStats(const ArrivalLabels& labels, const Eigen::MatrixXd& logPolicy,
                              Eigen::VectorXd* visits = nullptr) const override;
    // Several policies, one after another (ctf_episodes.cpp).
    std::vector<EpisodeStats> episodeStatsOf(const ArrivalLabels& labels,
                                             std::span<const Eigen::MatrixXd* const> probabilities,
                                             Eigen::VectorXd* visits = nullptr) const override;

    // The same product as an explicit TabularMdp (for tests and cross-checks; slow).
    TabularMdp toTabular(const ArrivalLabels& labels) const;

private:
    // g (arrival values), h and H (after battles and red's moves) into work: everything of the
    // backup but the assembly of Q.
    void afterRedMoves(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                       Workspace& work) const;
    void buildPropagationTables();
    void propagate(const ArrivalLabels& labels, const Eigen::MatrixXd& probability,
                   Eigen::VectorXd* visits, EpisodeStats& stats) const;

    const env::ctf::CtfModel& m_model;
    int m_cells = 0;
    int m_predicateCount = 0;
    std::vector<double> m_rho;
    // Red kernel in CSR form over cells.
    std::vector<int> m_redStart;
    std::vector<int> m_redTo;
    std::vector<double> m_redP;
    std::vector<int> m_blueMove;        // cell * 5 + a
    std::vector<std::uint8_t> m_battle; // blueCell * F + redCell
    std::vector<double> m_blueWin;      // per blue cell
    // The red kernel by destination cell (CSR), and per cell (b, r), stored at r * F + b, the
    // share of arriving mass that stays, that a battle moves to red-dead, and that a battle ends
    // (blue dies).
    std::vector<int> m_redInStart;
    std::vector<int> m_redInFrom;
    std::vector<double> m_redInP;
    Eigen::VectorXd m_redAliveT, m_redCaughtT, m_blueCaughtT;
};

} // namespace ltlens::learn
