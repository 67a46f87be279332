#include "env/ctf/ctf_product.h"

#include "automaton/fspa.h"
#include "logic/formula.h"
#include "util/errors.h"

#include <array>
#include <cmath>

namespace ltlens::learn {

using env::ctf::kActionCount;

CtfProduct::CtfProduct(const env::ctf::CtfModel& model, const logic::PredicateSet& predicates,
                       std::stop_token stop)
    : m_model(model)
    , m_cells(model.cellCount())
    , m_predicateCount(predicates.size())
{
    std::vector<int> featureOf;
    for (const auto& p : predicates.all()) {
        const auto f = model.featureIndex(p.feature);
        if (!f) {
            std::string known;
            for (const auto& n : env::ctf::featureNames())
                known += (known.empty() ? "" : ", ") + n;
            throw InputError("predicate '" + p.name + "': unknown feature '" + p.feature +
                             "' for capture-the-flag (known: " + known + ")");
        }
        featureOf.push_back(*f);
    }
    const int S = model.stateCount();
    m_rho.resize(static_cast<size_t>(S * m_predicateCount));
    for (int s = 0; s < S; ++s) {
        if ((s & 0xffff) == 0 && stop.stop_requested())
            throw Cancelled();
        for (int i = 0; i < m_predicateCount; ++i)
            m_rho[static_cast<size_t>(s * m_predicateCount + i)] =
                predicates[i].robustness(model.feature(s, featureOf[static_cast<size_t>(i)]));
    }

    const int F = m_cells;
    m_redStart.push_back(0);
    for (int r = 0; r < F; ++r) {
        for (const auto& mv : model.redMoves(r)) {
            m_redTo.push_back(mv.to);
            m_redP.push_back(mv.probability);
        }
        m_redStart.push_back(static_cast<int>(m_redTo.size()));
    }
    m_blueMove.resize(static_cast<size_t>(F * kActionCount));
    for (int b = 0; b < F; ++b)
        for (int a = 0; a < kActionCount; ++a)
            m_blueMove[static_cast<size_t>(b * kActionCount + a)] = model.blueMove(b, a);
    m_battle.resize(static_cast<size_t>(F * F));
    for (int b = 0; b < F; ++b)
        for (int r = 0; r < F; ++r)
            m_battle[static_cast<size_t>(b * F + r)] = model.battle(b, r) ? 1 : 0;
    m_blueWin.resize(static_cast<size_t>(F));
    for (int b = 0; b < F; ++b)
        m_blueWin[static_cast<size_t>(b)] = model.blueWinProbability(b);
    buildPropagationTables();
}

void CtfProduct::buildPropagationTables()
{
    const int F = m_cells;
    // The red kernel by destination, for a gather.
    std::vector<std::vector<std::pair<int, double>>> into(static_cast<size_t>(F));
    for (int r = 0; r < F; ++r)
        for (int k = m_redStart[static_cast<size_t>(r)]; k < m_redStart[static_cast<size_t>(r) + 1];
             ++k)
            into[static_cast<size_t>(m_redTo[static_cast<size_t>(k)])].emplace_back(
                r, m_redP[static_cast<size_t>(k)]);
    m_redInStart.assign(1, 0);
    for (const auto& moves : into) {
        for (const auto& [from, p] : moves) {
            m_redInFrom.push_back(from);
            m_redInP.push_back(p);
        }
        m_redInStart.push_back(static_cast<int>(m_redInFrom.size()));
    }
    // Where the mass arriving in cell (b, r) with red alive goes: it stays, or a battle sends
    // it to red-dead (blue won) or out of the game (blue died).
    // Indexed red's cell first (r * F + b), the order the propagation works in.
    m_redAliveT = Eigen::VectorXd::Ones(F * F);
    m_redCaughtT = Eigen::VectorXd::Zero(F * F);
    m_blueCaughtT = Eigen::VectorXd::Zero(F * F);
    for (int b = 0; b < F; ++b)
        for (int r = 0; r < F; ++r) {
            if (!m_battle[static_cast<size_t>(b * F + r)])
                continue;
            const double win = m_blueWin[static_cast<size_t>(b)];
            m_redAliveT(r * F + b) = 0.0;
            m_redCaughtT(r * F + b) = win;
            m_blueCaughtT(r * F + b) = 1.0 - win;
        }
}

void CtfProduct::qValues(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                         Eigen::MatrixXd& q) const
{
    Workspace work;
    qValues(labels, gamma, v, q, work);
}

void CtfProduct::afterRedMoves(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                               Workspace& work) const
{
    const int F = m_cells;
    const int FF = F * F;
    const int S = stateCount();
    // g(s'): what arriving in s' is worth.
    Eigen::VectorXd& g = work.arrivalValue;
    g.resize(S);
    for (int s = 0; s < S; ++s)
        g(s) = labels.reward(s) +
               (labels.arrival[static_cast<size_t>(s)] == Arrival::Continue ? gamma * v(s) : 0.0);
    // h(b', r') for red alive after both moved: battles kill red (blue wins) or blue (worth 0).
    Eigen::VectorXd& h = work.afterBattle;
    h.resize(FF);
    for (int b = 0; b < F; ++b) {
        const double win = m_blueWin[static_cast<size_t>(b)];
        for (int r = 0; r < F; ++r) {
            const int k = b * F + r;
            h(k) = m_battle[static_cast<size_t>(k)] ? win * g(FF + k) : g(k);
        }
    }
    // H(b', r) = sum_r' P_red(r, r') h(b', r')
    Eigen::VectorXd& H = work.afterRedMoves;
    H.resize(FF);
    for (int b = 0; b < F; ++b) {
        const double* hb = h.data() + b * F;
        for (int r = 0; r < F; ++r) {
            double sum = 0.0;
            for (int k = m_redStart[static_cast<size_t>(r)];
                 k < m_redStart[static_cast<size_t>(r) + 1]; ++k)
                sum += m_redP[static_cast<size_t>(k)] * hb[m_redTo[static_cast<size_t>(k)]];
            H(b * F + r) = sum;
        }
    }
}

void CtfProduct::qValues(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                         Eigen::MatrixXd& q, Workspace& work) const
{
    afterRedMoves(labels, gamma, v, work);
    const int F = m_cells;
    const int FF = F * F;
    const int S = stateCount();
    const Eigen::VectorXd& g = work.arrivalValue;
    const Eigen::VectorXd& H = work.afterRedMoves;
    q.resize(S, kActionCount);
    for (int a = 0; a < kActionCount; ++a) {
        double* qa = q.col(a).data();
        for (int b = 0; b < F; ++b) {
            const int nb = m_blueMove[static_cast<size_t>(b * kActionCount + a)];
            const double* Hrow = H.data() + nb * F;
            const double* gDead = g.data() + FF + nb * F;
            double* alive = qa + b * F;
            double* dead = qa + FF + b * F;
            for (int r = 0; r < F; ++r) {
                alive[r] = Hrow[r];
                dead[r] = gDead[r]; // a dead red does not move and no battle is fought
            }
        }
    }
}

void CtfProduct::softBackupInPlace(const ArrivalLabels& labels, const SoftViConfig& config,
                                   const Eigen::VectorXd& v, Eigen::VectorXd& tv,
                                   Workspace& work) const
{
    // Q(s, a) is a row of H (red alive) or of g (red dead) at blue's next cell, so the
    // log-sum-exp reads those rows where they are instead of a Q assembled from them.
    afterRedMoves(labels, config.gamma, v, work);
    const int F = m_cells;
    const int FF = F * F;
    tv.resize(stateCount());
    work.scratch.resize(F);
    std::array<const double*, kActionCount> columns{};
    for (int half = 0; half < 2; ++half) {
        const double* source =
            half == 0 ? work.afterRedMoves.data() : work.arrivalValue.data() + FF;
        for (int b = 0; b < F; ++b) {
            for (int a = 0; a < kActionCount; ++a)
                columns[static_cast<size_t>(a)] =
                    source + m_blueMove[static_cast<size_t>(b * kActionCount + a)] * F;
            logSumExpColumns(columns.data(), kActionCount, F, config.temperature,
                             tv.data() + half * FF + b * F, work.scratch.data(), config.kernels);
        }
    }
    tv.array() -= config.temperature * std::log(static_cast<double>(kActionCount));
}

SoftViSolution CtfProduct::solve(const ArrivalLabels& labels, const SoftViConfig& config,
                                 std::stop_token stop, const Eigen::VectorXd* initial) const
{
    SoftViSolution out;
    out.values =
        initial && initial->size() == stateCount() ? *initial : Eigen::VectorXd::Zero(stateCount());
    Eigen::MatrixXd q;
    Workspace work;
    const Operator T = [&](const Eigen::VectorXd& v, Eigen::VectorXd& tv) {
        softBackupInPlace(labels, config, v, tv, work);
    };
    out.stats = solveFixedPoint(out.values, T, config.solver, stop);
    qValues(labels, config.gamma, out.values, q, work);
    Eigen::VectorXd unused;
    softBackup(q, config.temperature, unused, &out.logPolicy, work.lse, work.scratch,
               config.kernels);
    return out;
}

Eigen::MatrixXd CtfProduct::evaluatePolicy(const ArrivalLabels& labels,
                                           const Eigen::MatrixXd& policy,
                                           const Eigen::VectorXd& cost, double gamma,
                                           const FixedPointConfig& solver, FixedPointStats* stats,
                                           std::stop_token stop) const
{
    Workspace work;
    const auto backup = [&](const Eigen::VectorXd& v, Eigen::MatrixXd& q) {
        qValues(labels, gamma, v, q, work);
    };
    return evaluatePolicyWith(backup, stateCount(), policy, cost, solver, stats, stop);
}

TabularMdp CtfProduct::toTabular(const ArrivalLabels& labels) const
{
    TabularMdp mdp;
    mdp.stateCount = stateCount();
    mdp.actionCount = kActionCount;
    mdp.outcomes.resize(static_cast<size_t>(mdp.stateCount * kActionCount));
    std::vector<std::pair<int, double>> succ;
    for (int s = 0; s < mdp.stateCount; ++s)
        for (int a = 0; a < kActionCount; ++a) {
            m_model.successors(s, a, succ);
            for (const auto& [next, p] : succ) {
                if (next == env::ctf::CtfModel::kBlueDead)
                    mdp.at(s, a).push_back({0, p, 0.0, true});
                else
                    mdp.at(s, a).push_back(
                        {next, p, labels.reward(next),
                         labels.arrival[static_cast<size_t>(next)] != Arrival::Continue});
            }
        }
    return mdp;
}

} // namespace ltlens::learn
