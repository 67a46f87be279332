#include "run_recorder.h"

#include "run_json.h"
#include "util/errors.h"
#include "util/sha256.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <random>
#include <set>

namespace ltlens::store {

using search::CandidateEvaluation;

namespace {

// Unique per run: the random tag tells apart two runs of one process and a reused pid.
std::string ownerId(std::int64_t run)
{
    std::random_device random;
    char tag[17];
    std::snprintf(tag, sizeof tag, "%08x%08x", random(), random());
    return claimOwner("run" + std::to_string(run) + "-" + tag);
}

} // namespace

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
    m_owner = ownerId(m_run.id);
    m_renewer = std::jthread([this](std::stop_token stop) { renewWhileRunning(stop); });
}

RunRecorder::~RunRecorder()
{
    m_renewer.request_stop();
    if (m_renewer.joinable())
        m_renewer.join();
    try {
        m_store->releaseClaims(m_owner);
    } catch (...) {
        // A store that cannot be written any more: the leases run out by themselves.
    }
}

void RunRecorder::renewWhileRunning(std::stop_token stop)
{
    std::mutex mutex;
    std::condition_variable_any wake;
    std::unique_lock lock(mutex);
    while (!wake.wait_for(lock, stop, std::chrono::seconds(kLeaseSeconds / 3),
                          [&] { return stop.stop_requested(); })) {
        try {
            m_store->renewClaims(m_owner, kLeaseSeconds);
        } catch (...) {
            // Not renewed: at worst another process computes the candidate too, with the same
            // numbers.
        }
    }
}

std::optional<search::SourcedEvaluation>
RunRecorder::obtain(const logic::CanonicalKey& key, bool mayDefer, std::stop_token stop,
                    const search::ComputeEvaluation& compute)
{
    for (;;) {
        switch (m_store->claim(m_context, key, m_owner, kLeaseSeconds)) {
        case RunStore::Claim::Claimed:
            try {
                // Storing it (evaluationFinished) ends the claim.
                return search::SourcedEvaluation{compute(stop), true, nullptr};
            } catch (...) {
                try {
                    m_store->releaseClaim(m_context, key, m_owner);
                } catch (...) {
                }
                throw;
            }
        case RunStore::Claim::Stored:
            if (auto stored = m_store->evaluation(m_context, key, m_names))
                return search::SourcedEvaluation{*stored, false, nullptr};
            continue;
        case RunStore::Claim::Busy:
            if (mayDefer)
                return std::nullopt;
            break;
        }
        // Another process is computing it: poll until it is stored or its lease runs out.
        for (int k = 0; k < 5; ++k) {
            if (stop.stop_requested())
                throw Cancelled();
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    }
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
    out.source = [this](const logic::CanonicalKey& key, bool mayDefer, std::stop_token stop,
                        const search::ComputeEvaluation& compute) {
        return obtain(key, mayDefer, stop, compute);
    };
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

EvaluationContext RunRecorder::phaseContext(std::int64_t steps, int replicates) const
{
    EvaluationContext c = m_context;
    c.learnerHash = sha256Hex(m_context.learnerHash + " race " + std::to_string(steps) + " x" +
                              std::to_string(replicates));
    return c;
}

search::RacePhases RunRecorder::racePhases()
{
    search::RacePhases phases;
    phases.recall = [this](const logic::CanonicalKey& key, std::int64_t steps,
                           int replicates) -> std::optional<CandidateEvaluation> {
        return m_store->evaluation(phaseContext(steps, replicates), key, m_names);
    };
    phases.keep = [this](const CandidateEvaluation& e, std::int64_t steps, int replicates) {
        m_store->keepEvaluation(phaseContext(steps, replicates), e, m_names);
        ++m_computed;
    };
    return phases;
}

void RunRecorder::linkFinalists(const std::vector<CandidateEvaluation>& finalists,
                                std::int64_t steps)
{
    for (const auto& e : finalists) {
        const int replicates = std::max(1, static_cast<int>(e.replicateWkl.size()));
        m_store->linkEvaluations(m_run.id, phaseContext(steps, replicates), {e.key});
    }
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
