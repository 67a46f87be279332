#include "exact_product.h"

#include "automaton/fspa.h"
#include "logic/formula.h"

#include <cmath>
#include <limits>
#include <span>

namespace ltlens::learn {

namespace {

// The robustness of one part on every state at once, from the predicates' robustness columns:
// the same min and max as logic::partRobustness, a column at a time.
Eigen::ArrayXd partRobustnessColumns(const logic::Explanation& e, logic::Part p,
                                     const Eigen::ArrayXXd& rho)
{
    const bool cnf = e.form(p) == logic::NormalForm::Cnf;
    Eigen::ArrayXd part, clause;
    for (int c = 0; c < 2; ++c) {
        bool present = false;
        for (int i = 0; i < e.predicateCount(); ++i) {
            if (e.part(i) != p || e.clause(i) != c)
                continue;
            const auto literal = e.negated(i) ? (-rho.col(i)).eval() : rho.col(i).eval();
            if (!present)
                clause = literal;
            else if (cnf)
                clause = clause.max(literal);
            else
                clause = clause.min(literal);
            present = true;
        }
        if (!present)
            continue;
        if (part.size() == 0)
            part = clause;
        else if (cnf)
            part = part.min(clause);
        else
            part = part.max(clause);
    }
    if (part.size() == 0)
        part = Eigen::ArrayXd::Constant(rho.rows(), cnf ? std::numeric_limits<double>::infinity()
                                                        : -std::numeric_limits<double>::infinity());
    return part;
}

} // namespace

const Eigen::ArrayXXd& ExactProduct::robustnessColumns() const
{
    std::call_once(m_columnsOnce, [this] {
        m_columns.resize(stateCount(), predicateCount());
        for (int s = 0; s < stateCount(); ++s)
            for (int i = 0; i < predicateCount(); ++i)
                m_columns(s, i) = robustnessRow(s)[i];
    });
    return m_columns;
}

ArrivalLabels ExactProduct::label(const logic::Explanation& e,
                                  const automaton::RewardConfig& reward, Kernels kernels) const
{
    if (kernels == Kernels::Scalar)
        return labelOneByOne(e, reward);
    const Eigen::ArrayXXd& rho = robustnessColumns();
    const Eigen::ArrayXd rhoF = partRobustnessColumns(e, logic::Part::F, rho);
    const Eigen::ArrayXd rhoG = partRobustnessColumns(e, logic::Part::G, rho);
    const Eigen::ArrayXd both = rhoF.min(rhoG);
    const int S = stateCount();
    ArrivalLabels out;
    out.arrival.resize(static_cast<size_t>(S));
    out.reward.resize(S);
    // automaton::Fspa::stepFromParts and automaton::transitionReward from the pending state,
    // written out so that the loop stays branch-free.
    const double pending =
        reward.kind == automaton::RewardConfig::Kind::Dense ? reward.scale * reward.beta : 0.0;
    for (int s = 0; s < S; ++s) {
        const bool trap = rhoG(s) <= 0.0;
        const bool goal = !trap && both(s) > 0.0;
        out.arrival[static_cast<size_t>(s)] =
            trap ? Arrival::Trap : (goal ? Arrival::Goal : Arrival::Continue);
        out.reward(s) = trap   ? reward.scale * (rhoG(s) - reward.trapPenalty)
                        : goal ? reward.scale * both(s)
                               : pending * both(s);
    }
    return out;
}

ArrivalLabels ExactProduct::labelOneByOne(const logic::Explanation& e,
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

std::vector<EpisodeStats>
ExactProduct::episodeStatsOf(const ArrivalLabels& labels,
                             std::span<const Eigen::MatrixXd* const> probabilities,
                             Eigen::VectorXd* visits) const
{
    std::vector<EpisodeStats> out;
    for (size_t k = 0; k < probabilities.size(); ++k)
        out.push_back(episodeStats(labels, probabilities[k]->array().log().matrix(),
                                   k == 0 ? visits : nullptr));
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
                Eigen::MatrixXd* logPolicy, Eigen::ArrayXd& lse, Eigen::ArrayXd& scratch,
                Kernels kernels)
{
    const Eigen::Index S = q.rows();
    lse.resize(S);
    scratch.resize(S);
    logSumExpRows(q.data(), S, static_cast<int>(q.cols()), tau, lse.data(), scratch.data(),
                  kernels);
    v.resize(S);
    v.array() = lse - tau * std::log(static_cast<double>(q.cols()));
    if (logPolicy) {
        logPolicy->resize(S, q.cols());
        for (Eigen::Index a = 0; a < q.cols(); ++a)
            logPolicy->col(a) = ((q.col(a).array() - lse) / tau).matrix();
    }
}

} // namespace ltlens::learn
