#pragma once

#include "coordinator.h"
#include "search/evaluation.h"

#include <future>
#include <mutex>
#include <string>
#include <unordered_map>

namespace ltlens::cluster {

// Rank 0's evaluator in a job of several ranks: candidates are evaluated by the workers, the
// rest (breakdowns, names, twin keys) by rank 0's own evaluator. Of exact twins (one twin key)
// only the first goes to a worker and the rest are copied from it, as one process does; so the
// results do not depend on which worker saw which twin. Solver states do not travel, so it
// never warm-starts.
class RemoteEvaluator final : public search::Evaluator {
public:
    RemoteEvaluator(const search::Evaluator& local, Coordinator& coordinator)
        : m_local(local)
        , m_coordinator(coordinator)
    {}
    search::CandidateEvaluation evaluate(const logic::Explanation& e,
                                         std::stop_token stop = {}) const override;
    search::StateBreakdown breakdown(const logic::Explanation& e,
                                     std::stop_token stop = {}) const override
    {
        return m_local.breakdown(e, stop);
    }
    const std::vector<std::string>& predicateNames() const override
    {
        return m_local.predicateNames();
    }
    std::optional<std::string> twinKey(const logic::Explanation& e) const override
    {
        return m_local.twinKey(e);
    }
    // Candidates copied from a twin instead of sent to a worker.
    int twinsCopied() const;

private:
    const search::Evaluator& m_local;
    Coordinator& m_coordinator;
    mutable std::mutex m_mutex;
    // The first evaluation of each twin key, or the one on its way.
    mutable std::unordered_map<std::string, std::shared_future<search::CandidateEvaluation>>
        m_twins;
    mutable int m_copied = 0;
};

} // namespace ltlens::cluster
