#include "run_recorder.h"

#include "run_json.h"

#include <set>

namespace ltlens::store {

using search::CandidateEvaluation;

RunRecorder::RunRecorder(std::shared_ptr<RunStore> store, const RunResult& base,
                         const EvaluationContext& context, const std::string& runHash)
    : m_store(std::move(store))
    , m_context(context)
    , m_names(base.predicateNames)
    , m_spaceClasses(base.spaceClasses)
{
    if (base.targetSpec)
        m_target = logic::canonicalKey(*base.targetSpec);
    auto stored = std::make_shared<Stored>(m_store->evaluations(m_context, m_names));
    m_storedAtStart = static_cast<int>(stored->size());
    m_stored = std::move(stored);
    m_run = m_store->beginRun(base, m_context, runHash);
}

void RunRecorder::attach(search::EvaluationCache& cache)
{
    cache.setFallback(
        [stored = m_stored](const logic::CanonicalKey& key) -> std::optional<CandidateEvaluation> {
            const auto it = stored->find(key);
            if (it == stored->end())
                return std::nullopt;
            return it->second;
        });
}

search::SearchEvents RunRecorder::wrap(search::SearchEvents events,
                                       const search::EvaluationCache& cache)
{
    search::SearchEvents out = events;
    out.evaluationFinished = [this, next = events.evaluationFinished](
                                 int start, const CandidateEvaluation& e, bool cached) {
        if (!cached) {
            m_store->addEvaluation(m_run.id, m_context, e, m_names);
            ++m_computed;
        }
        if (next)
            next(start, e, cached);
    };
    out.stepFinished = [this, &cache, next = events.stepFinished](const search::SearchTrace& t,
                                                                  const search::StepRecord& step) {
        m_store->linkEvaluations(m_run.id, m_context, step.candidates);
        saveTrace(t, false, cache);
        if (next)
            next(t, step);
    };
    out.searchFinished = [this, &cache,
                          next = events.searchFinished](const search::SearchTrace& t) {
        saveTrace(t, true, cache);
        if (next)
            next(t);
    };
    return out;
}

void RunRecorder::saveTrace(const search::SearchTrace& trace, bool finished,
                            const search::EvaluationCache& cache)
{
    Stored local;
    auto need = [&](const logic::CanonicalKey& k) {
        if (local.count(k))
            return;
        if (auto e = cache.find(k))
            local.emplace(k, *e);
    };
    for (const auto& step : trace.steps)
        for (const auto& k : step.candidates)
            need(k);
    if (trace.best)
        need(*trace.best);
    const EvaluationLookup lookup =
        [&](const logic::CanonicalKey& k) -> const CandidateEvaluation* {
        const auto it = local.find(k);
        return it == local.end() ? nullptr : &it->second;
    };
    m_store->saveTrace(m_run.id, trace.start, static_cast<int>(trace.steps.size()), finished,
                       traceJson(trace, lookup, m_names, m_spaceClasses, m_target).dump());
}

void RunRecorder::finish(const search::EvaluationCache& cache, RunStatus status, double wallSeconds,
                         const std::optional<search::Landscape>& landscape)
{
    std::vector<logic::CanonicalKey> keys;
    for (const auto& e : cache.ranked())
        keys.push_back(e.key);
    m_store->linkEvaluations(m_run.id, m_context, keys);
    m_store->finishRun(m_run.id, status, wallSeconds, landscape);
}

} // namespace ltlens::store
