#include "exact_product.h"

#include "automaton/fspa.h"
#include "logic/formula.h"

#include <cmath>
#include <span>

namespace ltlens::learn {

ArrivalLabels ExactProduct::label(const logic::Explanation& e,
                                  const automaton::RewardConfig& reward) const
{
    const int S = stateCount();
    const auto n = static_cast<size_t>(predicateCount());
    ArrivalLabels out;
    out.arrival.resize(static_cast<size_t>(S));
    out.reward.resize(S);
    for (int s = 0; s < S; ++s) {
        const std::span<const double> rho(robustnessRow(s), n);
        const double rhoF = logic::partRobustness(e, logic::Part::F, rho);
        const double rhoG = logic::partRobustness(e, logic::Part::G, rho);
        const int q = automaton::Fspa::stepFromParts(automaton::Fspa::kPending, rhoF, rhoG);
        out.arrival[static_cast<size_t>(s)] =
            q == automaton::Fspa::kGoal
                ? Arrival::Goal
                : (q == automaton::Fspa::kTrap ? Arrival::Trap : Arrival::Continue);
        out.reward(s) =
            automaton::transitionReward(reward, automaton::Fspa::kPending, q, rhoF, rhoG);
    }
    return out;
}

ArrivalLabels ExactProduct::gameLabels() const
{
    ArrivalLabels out;
    out.arrival.assign(static_cast<size_t>(stateCount()), Arrival::Continue);
    out.reward = Eigen::VectorXd::Zero(stateCount());
    return out;
}

void policyBackup(const Eigen::MatrixXd& q, const Eigen::MatrixXd& policy,
                  const Eigen::VectorXd& cost, Eigen::VectorXd& v)
{
    // Column by column: q and the policy are column-major, so this stays vectorised.
    if (cost.size())
        v = -cost;
    else
        v.setZero(q.rows());
    for (Eigen::Index a = 0; a < q.cols(); ++a)
        v.array() += q.col(a).array() * policy.col(a).array();
}

void softBackup(const Eigen::MatrixXd& q, double tau, Eigen::VectorXd& v,
                Eigen::MatrixXd* logPolicy, Eigen::ArrayXd& m, Eigen::ArrayXd& sum)
{
    const Eigen::Index S = q.rows();
    // Column-wise max keeps the loop vectorised (q is column-major).
    m = q.col(0).array();
    for (Eigen::Index a = 1; a < q.cols(); ++a)
        m = m.max(q.col(a).array());
    sum.setZero(S);
    for (Eigen::Index a = 0; a < q.cols(); ++a)
        sum += ((q.col(a).array() - m) / tau).exp();
    // lse = m + tau log(sum), kept in m.
    m += tau * sum.log();
    v.resize(S);
    v.array() = m - tau * std::log(static_cast<double>(q.cols()));
    if (logPolicy) {
        logPolicy->resize(S, q.cols());
        for (Eigen::Index a = 0; a < q.cols(); ++a)
            logPolicy->col(a) = ((q.col(a).array() - m) / tau).matrix();
    }
}

} // namespace ltlens::learn
