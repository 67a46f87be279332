#include "local_search.h"

#include "logic/space.h"
#include "util/errors.h"

#include <algorithm>
#include <unordered_set>

namespace ltlens::search {

const char* toString(StepKind kind)
{
    switch (kind) {
    case StepKind::Neighbourhood:
        return "neighbourhood";
    case StepKind::Expansion:
        return "expansion";
    case StepKind::Extension:
        return "extension";
    }
    return "neighbourhood";
}

bool betterCandidate(const CandidateEvaluation& a, const CandidateEvaluation& b)
{
    if (a.utility != b.utility)
        return a.utility > b.utility;
    return a.spec < b.spec;
}

namespace {

// A buffer entry keeps the bit vector that was evaluated: the search moves to that vector, not to
// its class representative, because the two have different neighbourhoods.
struct Entry {
    logic::Explanation vector;
    CandidateEvaluation eval;
};

bool betterEntry(const Entry& a, const Entry& b)
{
    return betterCandidate(a.eval, b.eval);
}

class OneStart {
public:
    OneStart(SearchTrace& trace, const LocalSearchOptions& options, const BatchEvaluator& evaluate,
             const StepListener& onStep, std::stop_token stop)
        : m_trace(trace)
        , m_options(options)
        , m_evaluate(evaluate)
        , m_onStep(onStep)
        , m_stop(std::move(stop))
    {}

    // Algorithm 2: the sorted buffer of candidates that passed the filter.
    std::vector<Entry> evalNeighbours(const logic::Explanation& phi, StepKind kind, int iteration)
    {
        std::vector<logic::Explanation> batch{phi};
        const auto nb = logic::neighbourhood(phi, m_options.space);
        batch.insert(batch.end(), nb.begin(), nb.end());
        std::vector<Entry> buffer = runBatch(batch, kind, iteration, phi);
        const auto self = logic::canonicalKey(phi);
        if (m_options.expansion && !buffer.empty() && buffer.front().eval.key == self) {
            const auto ex = logic::expansionSet(phi, m_options.space);
            if (!ex.empty()) {
                auto more = runBatch(ex, StepKind::Expansion, iteration, phi);
                buffer.insert(buffer.end(), more.begin(), more.end());
                std::sort(buffer.begin(), buffer.end(), betterEntry);
            }
        }
        return buffer;
    }

    void track(const CandidateEvaluation& c)
    {
        if (m_seen.insert(c.key).second)
            ++m_trace.evaluated;
        if (!c.passedFilter)
            return;
        if (!m_best || betterCandidate(c, *m_best)) {
            m_best = c;
            m_trace.best = c.key;
            m_trace.bestUtility = c.utility;
        }
    }

private:
    std::vector<Entry> runBatch(const std::vector<logic::Explanation>& batch, StepKind kind,
                                int iteration, const logic::Explanation& node)
    {
        if (m_stop.stop_requested())
            throw Cancelled();
        std::vector<CandidateEvaluation> results = m_evaluate(batch, node, m_stop);
        StepRecord record;
        record.iteration = iteration;
        record.kind = kind;
        record.node = node;
        if (results.size() != batch.size())
            throw std::logic_error("batch evaluator returned the wrong number of results");
        std::vector<Entry> passed;
        for (size_t k = 0; k < results.size(); ++k) {
            const auto& r = results[k];
            record.candidates.push_back(r.key);
            track(r);
            if (r.passedFilter)
                passed.push_back({batch[k], r});
        }
        std::sort(passed.begin(), passed.end(), betterEntry);
        m_trace.steps.push_back(record);
        if (m_onStep)
            m_onStep(m_trace, m_trace.steps.back());
        return passed;
    }

    SearchTrace& m_trace;
    const LocalSearchOptions& m_options;
    const BatchEvaluator& m_evaluate;
    const StepListener& m_onStep;
    std::stop_token m_stop;
    std::unordered_set<logic::CanonicalKey, logic::CanonicalKeyHash> m_seen;
    std::optional<CandidateEvaluation> m_best;
};

} // namespace

SearchTrace runLocalSearch(int startIndex, const logic::Explanation& start,
                           const LocalSearchOptions& options, const BatchEvaluator& evaluate,
                           const StepListener& onStep, std::stop_token stop)
{
    SearchTrace trace;
    trace.start = startIndex;
    trace.startNode = start;
    trace.path.push_back(start);
    OneStart search(trace, options, evaluate, onStep, stop);
    logic::Explanation phi = start;
    for (int m = 1; m <= options.maxSteps; ++m) {
        trace.iterations = m;
        const auto buffer = search.evalNeighbours(phi, StepKind::Neighbourhood, m);
        if (buffer.empty())
            break; // nothing passes the filter
        const auto self = logic::canonicalKey(phi);
        if (buffer.front().eval.key != self) {
            phi = buffer.front().vector;
            trace.path.push_back(phi);
            continue;
        }
        // phi is a local optimum of its (expanded) neighbourhood: extension.
        bool moved = false;
        for (int i = 1; i <= options.extensionSteps && i < static_cast<int>(buffer.size()); ++i) {
            const auto extended = search.evalNeighbours(buffer[static_cast<size_t>(i)].vector,
                                                        StepKind::Extension, m);
            if (!extended.empty() && extended.front().eval.utility > buffer.front().eval.utility) {
                phi = extended.front().vector;
                trace.path.push_back(phi);
                moved = true;
                break;
            }
        }
        if (!moved)
            break;
    }
    trace.final = phi;
    return trace;
}

} // namespace ltlens::search
