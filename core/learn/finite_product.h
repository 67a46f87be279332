#pragma once

#include "exact_product.h"
#include "logic/predicate.h"

#include <memory>
#include <string>
#include <vector>

#include <ltlens/finite_model.h>

namespace ltlens::learn {

// The product of any finite model with a candidate's automaton: the generic exact path. Soft
// value iteration backs up over the model's sparse rows; episode statistics propagate the state
// distribution over the horizon. A successor -1 ends the episode without a state (the
// environment ended it, as capture-the-flag's blue dying); arriving in a terminal state ends it
// after the automaton has read the state.
class FiniteProduct final : public ExactProduct {
public:
    // featureNames: the model's feature columns by name. InputError when a predicate names a
    // feature the model does not have.
    FiniteProduct(std::shared_ptr<const env::FiniteModel> model,
                  const std::vector<std::string>& featureNames,
                  const logic::PredicateSet& predicates);

    const env::FiniteModel& model() const { return *m_model; }
    int stateCount() const override { return m_model->stateCount; }
    int actionCount() const override { return m_model->actionCount; }
    int predicateCount() const override { return m_predicateCount; }
    const double* robustnessRow(int s) const override
    {
        return &m_rho[static_cast<size_t>(s) * static_cast<size_t>(m_predicateCount)];
    }

    SoftViSolution solve(const ArrivalLabels& labels, const SoftViConfig& config,
                         std::stop_token stop = {},
                         const Eigen::VectorXd* initial = nullptr) const override;
    Eigen::MatrixXd evaluatePolicy(const ArrivalLabels& labels, const Eigen::MatrixXd& policy,
                                   const Eigen::VectorXd& cost, double gamma,
                                   const FixedPointConfig& solver, FixedPointStats* stats = nullptr,
                                   std::stop_token stop = {}) const override;
    EpisodeStats episodeStats(const ArrivalLabels& labels, const Eigen::MatrixXd& logPolicy,
                              Eigen::VectorXd* visits = nullptr) const override;

private:
    // Q (states x actions) from V: sum over each row of p(s') g(s'), where g(s') is what
    // arriving in s' is worth.
    void qValues(const ArrivalLabels& labels, double gamma, const Eigen::VectorXd& v,
                 Eigen::VectorXd& g, Eigen::MatrixXd& q) const;

    std::shared_ptr<const env::FiniteModel> m_model;
    int m_predicateCount = 0;
    std::vector<double> m_rho;
    // The model's successors with -1 (the episode ends) replaced by stateCount, a sink whose
    // value is 0: the inner loops then run without a branch.
    std::vector<std::int32_t> m_successor;
    // The transitions by successor (the sink last): incoming entry k of state n comes from row
    // m_inRow[k] (s * actions + a) with probability m_inProbability[k]. Episode statistics
    // gather over these instead of scattering over the rows, which keeps the additions of one
    // step independent of each other.
    std::vector<std::int64_t> m_inStart; // stateCount + 2 offsets
    std::vector<std::int64_t> m_inRow;
    std::vector<double> m_inProbability;
};

} // namespace ltlens::learn
