#include "search_runner.h"

#include "exec/seeding.h"
#include "learn/rl/training_report.h"
#include "replicate_statistics.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <thread>
#include <unordered_map>

namespace ltlens::search {

void rankEvaluations(std::vector<CandidateEvaluation>& evaluations)
{
    std::sort(evaluations.begin(), evaluations.end(), [](const auto& a, const auto& b) {
        if (a.passedFilter != b.passedFilter)
            return a.passedFilter;
        return betterCandidate(a, b);
    });
}

void EvaluationCache::setFallback(Fallback fallback)
{
    std::lock_guard lock(m_mutex);
    m_fallback = std::move(fallback);
}

std::optional<CandidateEvaluation> EvaluationCache::find(const logic::CanonicalKey& key) const
{
    std::lock_guard lock(m_mutex);
    auto it = m_map.find(key);
    if (it != m_map.end())
        return it->second;
    if (!m_fallback)
        return std::nullopt;
    auto stored = m_fallback(key);
    if (stored)
        m_map.emplace(key, *stored);
    return stored;
}

void EvaluationCache::insert(const CandidateEvaluation& e)
{
    std::lock_guard lock(m_mutex);
    m_map.try_emplace(e.key, e);
}

int EvaluationCache::size() const
{
    std::lock_guard lock(m_mutex);
    return static_cast<int>(m_map.size());
}

std::vector<CandidateEvaluation> EvaluationCache::ranked() const
{
    std::vector<CandidateEvaluation> out;
    {
        std::lock_guard lock(m_mutex);
        out.reserve(m_map.size());
        for (const auto& [k, v] : m_map)
            out.push_back(v);
    }
    rankEvaluations(out);
    return out;
}

SearchRunner::SearchRunner(const Evaluator& evaluator, exec::WorkerPool& pool,
                           EvaluationCache& cache, SearchEvents events)
    : m_evaluator(evaluator)
    , m_pool(pool)
    , m_cache(cache)
    , m_events(std::move(events))
{}

std::optional<SourcedEvaluation> SearchRunner::evaluateOne(const logic::Explanation& e, int start,
                                                           bool mayDefer, std::stop_token stop,
                                                           const SolverStatePtr& from)
{
    SolverStatePtr solved;
    const ComputeEvaluation compute = [&](std::stop_token token) {
        if (m_events.evaluationStarted)
            m_events.evaluationStarted(start, e);
        learn::ProgressCallback report;
        if (m_events.trainingProgress)
            report = [&](const learn::TrainProgress& p) { m_events.trainingProgress(start, e, p); };
        const learn::TrainingReportScope scope(std::move(report));
        return m_evaluator.evaluateFrom(e, from, &solved, token);
    };
    std::optional<SourcedEvaluation> r;
    if (m_events.source)
        r = m_events.source(logic::canonicalKey(e), mayDefer, stop, compute);
    else
        r = SourcedEvaluation{compute(stop), true, nullptr};
    if (r && r->computed)
        r->state = std::move(solved);
    if (r && m_events.evaluationFinished)
        m_events.evaluationFinished(start, r->evaluation, !r->computed);
    return r;
}

exec::JobHandle<std::optional<SourcedEvaluation>> SearchRunner::submit(const logic::Explanation& e,
                                                                       int start, bool mayDefer,
                                                                       std::stop_token stop,
                                                                       SolverStatePtr from)
{
    return m_pool.submit([this, e, start, mayDefer, stop, from](const exec::JobContext& ctx) {
        // Stop when either the run or this job is cancelled.
        std::stop_source either;
        std::stop_callback onRun(stop, [&] { either.request_stop(); });
        std::stop_callback onJob(ctx.stopToken(), [&] { either.request_stop(); });
        return evaluateOne(e, start, mayDefer, either.get_token(), from);
    });
}

SolverStatePtr SearchRunner::keptState(const logic::CanonicalKey& key) const
{
    std::lock_guard lock(m_statesMutex);
    const auto it = m_states.find(key);
    return it == m_states.end() ? nullptr : it->second;
}

void SearchRunner::keepState(const logic::CanonicalKey& key, SolverStatePtr state)
{
    if (!state)
        return;
    std::lock_guard lock(m_statesMutex);
    if (!m_states.insert_or_assign(key, std::move(state)).second)
        return;
    m_stateOrder.push_back(key);
    while (m_stateOrder.size() > kKeptStates) {
        m_states.erase(m_stateOrder.front());
        m_stateOrder.pop_front();
    }
}

std::vector<CandidateEvaluation>
SearchRunner::evaluateBatch(const std::vector<logic::Explanation>& batch, int start,
                            std::stop_token stop, const logic::Explanation* node)
{
    SolverStatePtr from;
    if (node && m_evaluator.warmStarts()) {
        const auto nodeKey = logic::canonicalKey(*node);
        const bool inBatch = std::any_of(batch.begin(), batch.end(), [&](const auto& e) {
            return logic::canonicalKey(e) == nodeKey;
        });
        // A start node is evaluated on its own first, so that its neighbours can start from it.
        if (inBatch && !m_cache.find(nodeKey) && batch.size() > 1)
            evaluateBatch({*node}, start, stop);
        from = keptState(nodeKey);
    }
    std::vector<std::optional<CandidateEvaluation>> cached(batch.size());
    std::vector<std::optional<Job>> jobs(batch.size());
    std::vector<bool> owned(batch.size(), false);
    std::vector<logic::CanonicalKey> submitted;
    for (size_t k = 0; k < batch.size(); ++k) {
        const auto key = logic::canonicalKey(batch[k]);
        // The same class twice in one batch is evaluated once.
        if (std::find(submitted.begin(), submitted.end(), key) != submitted.end())
            continue;
        bool owner = false;
        jobs[k] = jobFor(batch[k], key, start, stop, from, cached[k], owner);
        owned[k] = owner;
        if (jobs[k])
            submitted.push_back(key);
    }
    // Candidates another process was computing come last, when they are likely stored; the
    // result does not depend on who computed what, only the time does.
    std::exception_ptr failure;
    for (bool mayDefer : {true, false}) {
        std::vector<size_t> deferred;
        for (size_t k = 0; k < jobs.size(); ++k) {
            if (!jobs[k])
                continue;
            const auto key = logic::canonicalKey(batch[k]);
            try {
                if (auto r = jobs[k]->get()) {
                    m_cache.insert(r->evaluation);
                    if (owned[k])
                        keepState(r->evaluation.key, std::move(r->state));
                } else {
                    deferred.push_back(k);
                }
            } catch (...) {
                if (!failure)
                    failure = std::current_exception();
            }
            if (owned[k])
                landed(key);
            jobs[k].reset();
        }
        if (failure || !mayDefer)
            break;
        for (size_t k : deferred) {
            jobs[k] = submit(batch[k], start, false, stop, from);
            owned[k] = false; // not shared with other batches
        }
    }
    if (failure)
        std::rethrow_exception(failure);
    std::vector<CandidateEvaluation> out;
    out.reserve(batch.size());
    for (size_t k = 0; k < batch.size(); ++k) {
        if (cached[k]) {
            // Cache hits are reported too, so observers see every candidate a step looked at.
            if (m_events.evaluationFinished)
                m_events.evaluationFinished(start, *cached[k], true);
            out.push_back(*cached[k]);
            continue;
        }
        auto hit = m_cache.find(logic::canonicalKey(batch[k]));
        if (!hit)
            throw std::logic_error("evaluation missing from the cache");
        out.push_back(*hit);
    }
    return out;
}

SearchTrace SearchRunner::runStart(int index, const logic::Explanation& startNode,
                                   const LocalSearchOptions& options, std::stop_token stop)
{
    const BatchEvaluator batch = [this, index](const std::vector<logic::Explanation>& b,
                                               const logic::Explanation& node, std::stop_token st) {
        return evaluateBatch(b, index, st, &node);
    };
    SearchTrace trace =
        runLocalSearch(index, startNode, options, batch, m_events.stepFinished, stop);
    if (m_events.searchFinished)
        m_events.searchFinished(trace);
    return trace;
}

std::optional<SearchRunner::Job>
SearchRunner::jobFor(const logic::Explanation& e, const logic::CanonicalKey& key, int start,
                     std::stop_token stop, const SolverStatePtr& from,
                     std::optional<CandidateEvaluation>& cached, bool& owner)
{
    std::lock_guard lock(m_flightMutex);
    if ((cached = m_cache.find(key)))
        return std::nullopt;
    if (const auto it = m_inFlight.find(key); it != m_inFlight.end())
        return it->second;
    owner = true;
    return m_inFlight.emplace(key, submit(e, start, true, stop, from)).first->second;
}

void SearchRunner::landed(const logic::CanonicalKey& key)
{
    std::lock_guard lock(m_flightMutex);
    m_inFlight.erase(key);
}

std::vector<SearchTrace> SearchRunner::runSearches(const std::vector<logic::Explanation>& starts,
                                                   const LocalSearchOptions& options,
                                                   std::stop_token stop)
{
    std::vector<SearchTrace> traces;
    if (!m_startsSideBySide || starts.size() < 2) {
        for (size_t k = 0; k < starts.size(); ++k)
            traces.push_back(runStart(static_cast<int>(k), starts[k], options, stop));
        return traces;
    }
    std::vector<std::optional<SearchTrace>> done(starts.size());
    std::vector<std::exception_ptr> failures(starts.size());
    {
        std::vector<std::jthread> drivers;
        for (size_t k = 0; k < starts.size(); ++k)
            drivers.emplace_back([&, k] {
                try {
                    done[k] = runStart(static_cast<int>(k), starts[k], options, stop);
                } catch (...) {
                    failures[k] = std::current_exception();
                }
            });
    }
    // The first start's error, as the starts one after another would have met it.
    for (const auto& f : failures)
        if (f)
            std::rethrow_exception(f);
    for (auto& t : done)
        traces.push_back(std::move(*t));
    return traces;
}

std::vector<std::vector<logic::Explanation>> exhaustiveChains(const logic::ExplanationSpace& space,
                                                              size_t length)
{
    const auto& classes = space.classes();
    std::unordered_map<logic::CanonicalKey, size_t, logic::CanonicalKeyHash> indexOf;
    for (size_t k = 0; k < classes.size(); ++k)
        indexOf.emplace(logic::canonicalKey(classes[k].canonical), k);
    std::vector<bool> visited(classes.size(), false);
    std::vector<size_t> walk;
    walk.reserve(classes.size());
    size_t firstUnvisited = 0;
    while (walk.size() < classes.size()) {
        while (visited[firstUnvisited])
            ++firstUnvisited;
        size_t current = firstUnvisited;
        for (;;) {
            visited[current] = true;
            walk.push_back(current);
            std::optional<size_t> next;
            for (const auto& n :
                 logic::neighbourhood(classes[current].canonical, space.options())) {
                const auto it = indexOf.find(logic::canonicalKey(n));
                if (it != indexOf.end() && !visited[it->second]) {
                    next = it->second;
                    break;
                }
            }
            if (!next)
                break;
            current = *next;
        }
    }
    std::vector<std::vector<logic::Explanation>> chains;
    for (size_t k = 0; k < walk.size(); ++k) {
        if (k % length == 0)
            chains.emplace_back();
        chains.back().push_back(classes[walk[k]].canonical);
    }
    return chains;
}

std::vector<CandidateEvaluation> SearchRunner::exhaustive(const logic::ExplanationSpace& space,
                                                          std::stop_token stop)
{
    // Chains of 16: short enough that two threads stay busy to the end, long enough that one
    // start from zero in 16 costs little.
    const auto chains = exhaustiveChains(space, 16);
    using ChainResult = std::vector<std::optional<SourcedEvaluation>>;
    std::vector<exec::JobHandle<ChainResult>> jobs;
    for (const auto& chain : chains)
        jobs.push_back(m_pool.submit([this, &chain, stop](const exec::JobContext& ctx) {
            std::stop_source either;
            std::stop_callback onRun(stop, [&] { either.request_stop(); });
            std::stop_callback onJob(ctx.stopToken(), [&] { either.request_stop(); });
            ChainResult results;
            SolverStatePtr from;
            for (const auto& e : chain) {
                if (const auto hit = m_cache.find(logic::canonicalKey(e))) {
                    if (m_events.evaluationFinished)
                        m_events.evaluationFinished(-1, *hit, true);
                    results.emplace_back();
                    continue;
                }
                auto r = evaluateOne(e, -1, true, either.get_token(), from);
                if (r && r->state)
                    from = r->state;
                if (r)
                    r->state.reset(); // kept only along the chain
                results.push_back(std::move(r));
            }
            return results;
        }));
    std::exception_ptr failure;
    for (auto& job : jobs) {
        try {
            for (auto& r : job.get())
                if (r)
                    m_cache.insert(r->evaluation);
        } catch (...) {
            if (!failure)
                failure = std::current_exception();
        }
    }
    if (failure)
        std::rethrow_exception(failure);
    // What was deferred because another process was computing it.
    std::vector<logic::Explanation> missing;
    for (const auto& c : space.classes())
        if (!m_cache.find(logic::canonicalKey(c.canonical)))
            missing.push_back(c.canonical);
    if (!missing.empty())
        evaluateBatch(missing, -1, stop);
    std::vector<CandidateEvaluation> out;
    out.reserve(space.classes().size());
    for (const auto& c : space.classes()) {
        auto hit = m_cache.find(logic::canonicalKey(c.canonical));
        if (!hit)
            throw std::logic_error("evaluation missing from the cache");
        out.push_back(std::move(*hit));
    }
    return out;
}

LocalSearchOptions localSearchOptions(const Experiment& experiment)
{
    LocalSearchOptions o;
    o.space = experiment.spaceOptions();
    o.maxSteps = experiment.search.maxSteps;
    o.extensionSteps = experiment.search.extensionSteps;
    o.expansion = experiment.search.expansion;
    return o;
}

std::vector<logic::Explanation> drawStarts(const logic::ExplanationSpace& space, int count,
                                           std::uint64_t seed, StartDistribution distribution)
{
    std::mt19937_64 rng(exec::deriveSeed(seed, "search-starts"));
    std::vector<logic::Explanation> starts;
    if (distribution == StartDistribution::Classes) {
        std::uniform_int_distribution<int> pick(0, space.classCount() - 1);
        for (int k = 0; k < count; ++k)
            starts.push_back(space.classes()[static_cast<size_t>(pick(rng))].canonical);
        return starts;
    }
    std::uniform_int_distribution<std::uint64_t> pick(0, space.vectorSpace() - 1);
    while (static_cast<int>(starts.size()) < count) {
        const logic::Explanation e = space.vectorAt(pick(rng));
        if (logic::isInSpace(e, space.options()))
            starts.push_back(e);
    }
    return starts;
}

int literalCount(const CandidateEvaluation& e)
{
    return e.canonical.countIn(logic::Part::F) + e.canonical.countIn(logic::Part::G);
}

double twinLimit(double score)
{
    return score + kTwinTolerance + kTwinRelativeTolerance * std::abs(score);
}

bool isTwin(const CandidateEvaluation& a, const CandidateEvaluation& b)
{
    const double larger = std::max(std::abs(a.rankedScore()), std::abs(b.rankedScore()));
    return std::abs(a.rankedScore() - b.rankedScore()) <=
           kTwinTolerance + kTwinRelativeTolerance * larger;
}

namespace {

// The answer chosen by the replicates' mean wKLs, reported with the evaluations as they are.
Answer answerByReplicateMean(const std::vector<CandidateEvaluation>& evaluations,
                             double relativeTolerance)
{
    std::vector<CandidateEvaluation> byMean = evaluations;
    std::unordered_map<logic::CanonicalKey, const CandidateEvaluation*, logic::CanonicalKeyHash>
        original;
    for (size_t k = 0; k < byMean.size(); ++k) {
        byMean[k].wkl = replicateSummary(byMean[k]).mean;
        byMean[k].utility = -byMean[k].wkl; // what betterCandidate ranks by
        original.emplace(byMean[k].key, &evaluations[k]);
    }
    Answer answer = answerOf(byMean, relativeTolerance);
    const auto restore = [&](CandidateEvaluation& e) { e = *original.at(e.key); };
    if (answer.best)
        restore(*answer.best);
    for (auto& e : answer.twins)
        restore(e);
    for (auto& e : answer.nearTies)
        restore(e);
    answer.plausible = plausibleSetOf(evaluations, answer.nearTies);
    return answer;
}

} // namespace

Answer answerOf(const std::vector<CandidateEvaluation>& evaluations, double relativeTolerance,
                AnswerScore score)
{
    if (score == AnswerScore::ReplicateMean)
        return answerByReplicateMean(evaluations, relativeTolerance);
    Answer answer;
    for (const auto& e : evaluations)
        if (e.passedFilter && (!answer.best || betterCandidate(e, *answer.best)))
            answer.best = e;
    if (!answer.best)
        return answer;
    // The twins of the lowest wKL are one answer; the simplest formula among them stands for it.
    std::set<logic::CanonicalKey> seen;
    for (const auto& e : evaluations)
        if (e.passedFilter && isTwin(e, *answer.best) && seen.insert(e.key).second)
            answer.twins.push_back(e);
    std::sort(answer.twins.begin(), answer.twins.end(),
              [](const CandidateEvaluation& a, const CandidateEvaluation& b) {
                  if (literalCount(a) != literalCount(b))
                      return literalCount(a) < literalCount(b);
                  return a.spec < b.spec;
              });
    answer.best = answer.twins.front();
    const double limit = answer.best->rankedScore() * (1.0 + relativeTolerance) + 1e-15;
    for (const auto& e : evaluations)
        if (e.passedFilter && e.rankedScore() <= limit)
            answer.nearTies.push_back(e);
    std::sort(answer.nearTies.begin(), answer.nearTies.end(), betterCandidate);
    const auto answerTie = std::find_if(answer.nearTies.begin(), answer.nearTies.end(),
                                        [&](const auto& e) { return e.key == answer.best->key; });
    std::rotate(answer.nearTies.begin(), answerTie, answerTie + 1);
    answer.plausible = plausibleSetOf(evaluations, answer.nearTies);
    return answer;
}

namespace {

struct ReplayOutcome {
    std::optional<logic::CanonicalKey> best;
    int evaluated = 0;
};

ReplayOutcome replay(const logic::Explanation& start, const LocalSearchOptions& options,
                     const std::unordered_map<logic::CanonicalKey, CandidateEvaluation,
                                              logic::CanonicalKeyHash>& table)
{
    const BatchEvaluator lookup = [&](const std::vector<logic::Explanation>& batch,
                                      const logic::Explanation&, std::stop_token) {
        std::vector<CandidateEvaluation> out;
        out.reserve(batch.size());
        for (const auto& e : batch) {
            auto it = table.find(logic::canonicalKey(e));
            if (it == table.end())
                throw std::logic_error("landscape: a candidate was not evaluated");
            out.push_back(it->second);
        }
        return out;
    };
    const SearchTrace t = runLocalSearch(0, start, options, lookup);
    return {t.best, t.evaluated};
}

} // namespace

Landscape analyseLandscape(const logic::ExplanationSpace& space,
                           const std::vector<CandidateEvaluation>& all,
                           const LocalSearchOptions& options, exec::WorkerPool* pool)
{
    std::unordered_map<logic::CanonicalKey, CandidateEvaluation, logic::CanonicalKeyHash> table;
    for (const auto& e : all)
        table.emplace(e.key, e);
    if (static_cast<int>(table.size()) < space.classCount())
        throw InputError("landscape: needs every class evaluated (" + std::to_string(table.size()) +
                         " of " + std::to_string(space.classCount()) + ")");
    Landscape out;
    out.best = answerOf(all, 0.0).best;

    std::vector<logic::Explanation> vectorStarts;
    for (std::uint64_t i = 0; i < space.vectorSpace(); ++i) {
        const auto e = space.vectorAt(i);
        if (logic::isInSpace(e, space.options()))
            vectorStarts.push_back(e);
    }
    std::vector<logic::Explanation> classStarts;
    for (const auto& c : space.classes())
        classStarts.push_back(c.canonical);

    auto run = [&](const std::vector<logic::Explanation>& starts) {
        if (pool)
            return exec::parallelMap(*pool, starts,
                                     [&](const logic::Explanation& s, const exec::JobContext&) {
                                         return replay(s, options, table);
                                     });
        std::vector<ReplayOutcome> r;
        for (const auto& s : starts)
            r.push_back(replay(s, options, table));
        return r;
    };
    const auto vectorOutcomes = run(vectorStarts);
    const auto classOutcomes = run(classStarts);
    out.vectorStarts = static_cast<int>(vectorStarts.size());
    out.classStarts = static_cast<int>(classStarts.size());

    std::map<std::pair<std::string, logic::CanonicalKey>, LandscapeOptimum> optima;
    auto count = [&](const std::vector<ReplayOutcome>& outcomes, bool vectors) {
        double hits = 0.0;
        for (const auto& o : outcomes) {
            out.meanEvaluated += vectors ? o.evaluated : 0;
            if (!o.best)
                continue;
            const auto& e = table.at(*o.best);
            auto& opt = optima[{e.spec, e.key}];
            opt.key = e.key;
            opt.spec = e.spec;
            opt.wkl = e.rankedScore();
            (vectors ? opt.vectorStarts : opt.classStarts) += 1;
            if (out.best && isTwin(e, *out.best))
                hits += 1.0;
        }
        return outcomes.empty() ? 0.0 : hits / static_cast<double>(outcomes.size());
    };
    out.successVectors = count(vectorOutcomes, true);
    out.successClasses = count(classOutcomes, false);
    out.meanEvaluated /= std::max<size_t>(1, vectorOutcomes.size());
    for (auto& [k, v] : optima)
        out.optima.push_back(v);
    std::sort(out.optima.begin(), out.optima.end(), [](const auto& a, const auto& b) {
        if (a.vectorStarts != b.vectorStarts)
            return a.vectorStarts > b.vectorStarts;
        return a.spec < b.spec;
    });
    return out;
}

} // namespace ltlens::search
