#pragma once

#include "coordinator.h"
#include "search/evaluation.h"

namespace ltlens::cluster {

// Rank 0's evaluator in a job of several ranks: candidates are evaluated by the workers, the
// rest (breakdowns, names) by rank 0's own evaluator. Solver states do not travel, so it never
// warm-starts.
class RemoteEvaluator final : public search::Evaluator {
public:
    RemoteEvaluator(const search::Evaluator& local, Coordinator& coordinator)
        : m_local(local)
        , m_coordinator(coordinator)
    {}
    search::CandidateEvaluation evaluate(const logic::Explanation& e,
                                         std::stop_token stop = {}) const override
    {
        return m_coordinator.evaluate(e, stop);
    }
    search::StateBreakdown breakdown(const logic::Explanation& e,
                                     std::stop_token stop = {}) const override
    {
        return m_local.breakdown(e, stop);
    }
    const std::vector<std::string>& predicateNames() const override
    {
        return m_local.predicateNames();
    }

private:
    const search::Evaluator& m_local;
    Coordinator& m_coordinator;
};

} // namespace ltlens::cluster
