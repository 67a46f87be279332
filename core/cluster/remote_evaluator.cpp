#include "remote_evaluator.h"

#include "util/errors.h"

#include <chrono>

namespace ltlens::cluster {

search::CandidateEvaluation RemoteEvaluator::evaluate(const logic::Explanation& e,
                                                      std::stop_token stop) const
{
    const auto started = std::chrono::steady_clock::now();
    const auto key = m_local.twinKey(e);
    if (!key)
        return m_coordinator.evaluate(e, stop);
    std::promise<search::CandidateEvaluation> mine;
    std::shared_future<search::CandidateEvaluation> first;
    {
        std::lock_guard lock(m_mutex);
        const auto it = m_twins.find(*key);
        if (it == m_twins.end())
            m_twins.emplace(*key, mine.get_future().share());
        else
            first = it->second;
    }
    if (!first.valid()) {
        try {
            auto r = m_coordinator.evaluate(e, stop);
            mine.set_value(r);
            return r;
        } catch (...) {
            // A later twin tries again (after a stop, or a failure this run reports anyway).
            {
                std::lock_guard lock(m_mutex);
                m_twins.erase(*key);
            }
            mine.set_exception(std::current_exception());
            throw;
        }
    }
    while (first.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready)
        if (stop.stop_requested())
            throw Cancelled();
    const auto twin = first.get();
    {
        std::lock_guard lock(m_mutex);
        ++m_copied;
    }
    return search::twinCopy(
        twin, e, m_local.predicateNames(),
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
}

int RemoteEvaluator::twinsCopied() const
{
    std::lock_guard lock(m_mutex);
    return m_copied;
}

} // namespace ltlens::cluster
