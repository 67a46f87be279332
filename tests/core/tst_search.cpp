// Local search, the search runner and the landscape analysis on fake utility tables over the
// N = 3 clause space, so that every outcome is known exactly.
#include "exec/worker_pool.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "logic/space.h"
#include "search/evaluation.h"
#include "search/local_search.h"
#include "search/search_runner.h"
#include "util/errors.h"

#include <algorithm>
#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <unordered_map>
#include <unordered_set>

#include <QtTest>

using namespace ltlens;
using namespace ltlens::logic;
using namespace ltlens::search;

namespace {

const std::vector<std::string> kNames{"a", "b", "c"};
const SpaceOptions kOptions{3, true, false};
const PredicateSet kPredicates = PredicateSet::fromNames(kNames);

const ExplanationSpace& space()
{
    static const ExplanationSpace s(kOptions, kNames);
    return s;
}

Explanation parse(const char* text)
{
    return parseExplanation(text, kPredicates);
}

using Table = std::unordered_map<CanonicalKey, CandidateEvaluation, CanonicalKeyHash>;

CandidateEvaluation makeEvaluation(const Explanation& e, double wkl, bool passed = true)
{
    CandidateEvaluation r;
    r.canonical = canonicalize(e);
    r.key = canonicalKey(r.canonical);
    r.spec = toReference(r.canonical, kNames);
    r.wkl = wkl;
    r.utility = -wkl;
    r.expectedReturn = passed ? 1.0 : 0.0;
    r.passedFilter = passed;
    return r;
}

// The unimodal landscape around T = F(a & !b) & G(c): wKL = 10 (negation and part mismatches)
// + (truth table of phi_F differs) + (truth table of phi_G differs). From every bit vector but
// T's some single flip lowers it, so greedy descent ends at T from every start.
const Explanation kTarget = parse("F(a & !b) & G(c)");

double distanceToTarget(const Explanation& e)
{
    const Explanation c = canonicalize(e);
    int mismatches = 0;
    for (int i = 0; i < 3; ++i)
        mismatches += (c.negated(i) != kTarget.negated(i)) + (c.part(i) != kTarget.part(i));
    return 10.0 * mismatches +
           (truthTable(c, Part::F) != truthTable(kTarget, Part::F) ? 1.0 : 0.0) +
           (truthTable(c, Part::G) != truthTable(kTarget, Part::G) ? 1.0 : 0.0);
}

Table unimodalTable()
{
    Table t;
    for (const auto& c : space().classes())
        t.emplace(c.key, makeEvaluation(c.canonical, distanceToTarget(c.canonical)));
    return t;
}

// A strict local optimum: T with a and c negated. It is two negation flips from T, so neither
// T nor anything better is in its neighbourhood or its expansion set; only an extension step
// (through "T with c negated" or "T with a negated") reaches T.
Explanation localOptimum()
{
    Explanation l = kTarget;
    l.setNegated(0, !l.negated(0));
    l.setNegated(2, !l.negated(2));
    return canonicalize(l);
}

Table twoOptimaTable()
{
    Table t = unimodalTable();
    t[canonicalKey(localOptimum())] = makeEvaluation(localOptimum(), 0.5);
    return t;
}

BatchEvaluator lookup(const Table& table, int* calls = nullptr)
{
    return [&table, calls](const std::vector<Explanation>& batch, const Explanation&,
                           std::stop_token) {
        std::vector<CandidateEvaluation> out;
        for (const auto& e : batch) {
            out.push_back(table.at(canonicalKey(e)));
            if (calls)
                ++*calls;
        }
        return out;
    };
}

std::vector<Explanation> allVectorStarts()
{
    std::vector<Explanation> starts;
    for (std::uint64_t i = 0; i < space().vectorSpace(); ++i) {
        const Explanation e = space().vectorAt(i);
        if (isInSpace(e, kOptions))
            starts.push_back(e);
    }
    return starts;
}

LocalSearchOptions options(int extensionSteps = 3, bool expansion = true, int maxSteps = 10)
{
    LocalSearchOptions o;
    o.space = kOptions;
    o.maxSteps = maxSteps;
    o.extensionSteps = extensionSteps;
    o.expansion = expansion;
    return o;
}

// The best candidate of a batch that passed the filter, by the search's own order.
std::optional<CandidateEvaluation> bestOf(const Table& table, const std::vector<CanonicalKey>& keys)
{
    std::optional<CandidateEvaluation> best;
    for (const auto& k : keys) {
        const auto& e = table.at(k);
        if (e.passedFilter && (!best || betterCandidate(e, *best)))
            best = e;
    }
    return best;
}

std::vector<CanonicalKey> keysOf(const std::vector<Explanation>& es)
{
    std::vector<CanonicalKey> keys;
    for (const auto& e : es)
        keys.push_back(canonicalKey(e));
    return keys;
}

// An Evaluator over a table that counts its calls per class, thread-safely.
class CountingEvaluator : public Evaluator {
public:
    explicit CountingEvaluator(Table table)
        : m_table(std::move(table))
    {}
    CandidateEvaluation evaluate(const Explanation& e, std::stop_token) const override
    {
        const auto key = canonicalKey(e);
        {
            std::lock_guard lock(m_mutex);
            ++m_calls[key];
        }
        m_total.fetch_add(1);
        return m_table.at(key);
    }
    StateBreakdown breakdown(const Explanation&, std::stop_token) const override { return {}; }
    const std::vector<std::string>& predicateNames() const override { return kNames; }

    std::map<CanonicalKey, int> calls() const
    {
        std::lock_guard lock(m_mutex);
        return m_calls;
    }
    int total() const { return m_total.load(); }

private:
    Table m_table;
    mutable std::mutex m_mutex;
    mutable std::map<CanonicalKey, int> m_calls;
    mutable std::atomic<int> m_total{0};
};

bool sameTrace(const SearchTrace& a, const SearchTrace& b)
{
    if (a.steps.size() != b.steps.size())
        return false;
    for (size_t k = 0; k < a.steps.size(); ++k) {
        const auto& x = a.steps[k];
        const auto& y = b.steps[k];
        if (x.iteration != y.iteration || x.kind != y.kind || !(x.node == y.node) ||
            x.candidates != y.candidates)
            return false;
    }
    return a.start == b.start && a.startNode == b.startNode && a.path == b.path &&
           a.final == b.final && a.best == b.best && a.bestUtility == b.bestUtility &&
           a.evaluated == b.evaluated && a.iterations == b.iterations;
}

} // namespace

class TestSearch : public QObject {
    Q_OBJECT
private slots:
    void theSpaceIsTheOneWeThinkItIs()
    {
        QCOMPARE(space().classCount(), int(unimodalTable().size()));
        QVERIFY(space().classCount() > 50);
        QCOMPARE(distanceToTarget(kTarget), 0.0);
        QCOMPARE(distanceToTarget(localOptimum()), 22.0); // two negations, phi_F and phi_G
        QVERIFY(isInSpace(localOptimum(), kOptions));
    }

    void unimodalEveryStartEndsAtTheBest()
    {
        const Table table = unimodalTable();
        const auto target = canonicalKey(kTarget);
        const auto starts = allVectorStarts();
        QCOMPARE(std::int64_t(starts.size()), space().bitVectorCount());
        for (const auto& o : {options(3, true), options(0, false)}) {
            for (size_t k = 0; k < starts.size(); ++k) {
                const SearchTrace t = runLocalSearch(int(k), starts[k], o, lookup(table));
                QVERIFY(t.best.has_value());
                QVERIFY2(*t.best == target,
                         qPrintable(QString::fromStdString(toReference(starts[k], kNames))));
                QVERIFY(canonicalKey(t.final) == target);
                QCOMPARE(t.bestUtility, 0.0);
                QCOMPARE(t.start, int(k));
                QVERIFY(t.startNode == starts[k]);
                QVERIFY(t.path.front() == starts[k]);
                QVERIFY(t.path.back() == t.final);
                // Every move strictly improves.
                for (size_t p = 1; p < t.path.size(); ++p)
                    QVERIFY(distanceToTarget(t.path[p]) < distanceToTarget(t.path[p - 1]));
                QCOMPARE(t.iterations, int(t.path.size()));
            }
        }
    }

    void extensionEscapesAStrictLocalOptimum()
    {
        const Table table = twoOptimaTable();
        const Explanation l = localOptimum();
        // l is strictly best of its neighbourhood and its expansion set.
        for (const auto& nb : neighbourhood(l, kOptions))
            QVERIFY(table.at(canonicalKey(nb)).wkl > 0.5);
        for (const auto& ex : expansionSet(l, kOptions))
            QVERIFY(table.at(canonicalKey(ex)).wkl > 0.5);

        for (bool expansion : {true, false}) {
            const SearchTrace stuck = runLocalSearch(0, l, options(0, expansion), lookup(table));
            QVERIFY(canonicalKey(stuck.final) == canonicalKey(l));
            QVERIFY(*stuck.best == canonicalKey(l));
            QCOMPARE(stuck.bestUtility, -0.5);
            QCOMPARE(stuck.iterations, 1);
            QCOMPARE(int(stuck.path.size()), 1);
            for (const auto& s : stuck.steps)
                QVERIFY(s.kind != StepKind::Extension);

            const SearchTrace escaped = runLocalSearch(0, l, options(3, expansion), lookup(table));
            QVERIFY(canonicalKey(escaped.final) == canonicalKey(kTarget));
            QVERIFY(*escaped.best == canonicalKey(kTarget));
            QCOMPARE(escaped.bestUtility, 0.0);
            // The move out of l came from an extension step of iteration 1, whose node is one of
            // the next best candidates after l (wKL 11).
            const auto target = canonicalKey(kTarget);
            const auto ext =
                std::find_if(escaped.steps.begin(), escaped.steps.end(), [&](const StepRecord& s) {
                    return s.kind == StepKind::Extension &&
                           std::find(s.candidates.begin(), s.candidates.end(), target) !=
                               s.candidates.end();
                });
            QVERIFY(ext != escaped.steps.end());
            QCOMPARE(ext->iteration, 1);
            QCOMPARE(table.at(canonicalKey(ext->node)).wkl, 11.0);
            for (auto it = escaped.steps.begin(); it != ext; ++it)
                QVERIFY(it->iteration == 1);
            QVERIFY(escaped.path.size() >= 2);
            QVERIFY(canonicalKey(escaped.path[1]) == canonicalKey(kTarget));
        }
    }

    // The expansion set is evaluated right after a neighbourhood exactly when the node is the
    // best (passing) candidate of it.
    void expansionOnlyAtNeighbourhoodOptima()
    {
        const auto starts = allVectorStarts();
        int expansions = 0, notBest = 0;
        for (const Table& table : {unimodalTable(), twoOptimaTable()}) {
            for (bool expansion : {true, false}) {
                for (size_t k = 0; k < starts.size(); k += 7) {
                    const SearchTrace t =
                        runLocalSearch(0, starts[k], options(3, expansion), lookup(table));
                    for (size_t i = 0; i < t.steps.size(); ++i) {
                        const auto& s = t.steps[i];
                        if (s.kind == StepKind::Expansion) {
                            // Only right after the node's own neighbourhood.
                            QVERIFY(expansion);
                            QVERIFY(i > 0);
                            QVERIFY(t.steps[i - 1].kind != StepKind::Expansion);
                            QVERIFY(t.steps[i - 1].node == s.node);
                            QVERIFY(s.candidates == keysOf(expansionSet(s.node, kOptions)));
                            continue;
                        }
                        // A neighbourhood batch: the node first, then N(node).
                        std::vector<CanonicalKey> expected{canonicalKey(s.node)};
                        const auto nb = keysOf(neighbourhood(s.node, kOptions));
                        expected.insert(expected.end(), nb.begin(), nb.end());
                        QVERIFY(s.candidates == expected);
                        const auto best = bestOf(table, s.candidates);
                        const bool nodeIsBest = best && best->key == canonicalKey(s.node);
                        const bool next =
                            i + 1 < t.steps.size() && t.steps[i + 1].kind == StepKind::Expansion;
                        QCOMPARE(next, expansion && nodeIsBest &&
                                           !expansionSet(s.node, kOptions).empty());
                        expansions += next ? 1 : 0;
                        notBest += nodeIsBest ? 0 : 1;
                    }
                }
            }
        }
        QVERIFY(expansions > 10);
        QVERIFY(notBest > 10);
    }

    void filteredCandidatesAreNeverMovedTo()
    {
        // T and everything with c negated fail the filter; T keeps the best utility of all.
        Table table = unimodalTable();
        for (auto& [key, e] : table)
            if (e.canonical.negated(2) || key == canonicalKey(kTarget)) {
                e.passedFilter = false;
                e.expectedReturn = 0.0;
            }
        const auto starts = allVectorStarts();
        int filteredStarts = 0;
        for (size_t k = 0; k < starts.size(); ++k) {
            const SearchTrace t = runLocalSearch(0, starts[k], options(), lookup(table));
            for (size_t p = 1; p < t.path.size(); ++p)
                QVERIFY(table.at(canonicalKey(t.path[p])).passedFilter);
            if (t.best) {
                QVERIFY(table.at(*t.best).passedFilter);
                QVERIFY(*t.best != canonicalKey(kTarget));
            }
            filteredStarts += table.at(canonicalKey(starts[k])).passedFilter ? 0 : 1;
        }
        QVERIFY(filteredStarts > 0);

        // Nothing passes: one neighbourhood, no move, no best.
        Table none = unimodalTable();
        for (auto& [key, e] : none)
            e.passedFilter = false;
        for (size_t k = 0; k < starts.size(); k += 11) {
            const SearchTrace t = runLocalSearch(0, starts[k], options(), lookup(none));
            QCOMPARE(t.iterations, 1);
            QCOMPARE(int(t.steps.size()), 1);
            QVERIFY(t.steps[0].kind == StepKind::Neighbourhood);
            QCOMPARE(int(t.path.size()), 1);
            QVERIFY(t.final == starts[k]);
            QVERIFY(!t.best.has_value());
            QCOMPARE(t.evaluated, int(t.steps[0].candidates.size()));
        }
    }

    void maxStepsCapsIterations()
    {
        const Table table = unimodalTable();
        // A start far from T: every negation and two parts differ.
        const Explanation far = parse("F(!c) & G(!a | b)");
        const SearchTrace full = runLocalSearch(0, far, options(3, true, 50), lookup(table));
        QVERIFY(canonicalKey(full.final) == canonicalKey(kTarget));
        QVERIFY(full.path.size() >= 4);
        for (int cap = 1; cap <= 3; ++cap) {
            int calls = 0;
            const SearchTrace t =
                runLocalSearch(0, far, options(3, true, cap), lookup(table, &calls));
            QCOMPARE(t.iterations, cap);
            QCOMPARE(int(t.path.size()), cap + 1);
            QVERIFY(std::equal(t.path.begin(), t.path.end(), full.path.begin()));
            for (const auto& s : t.steps)
                QVERIFY(s.iteration <= cap);
            QVERIFY(t.final == t.path.back());
            QVERIFY(calls > 0);
        }
    }

    void runnerIsThreadCountIndependentAndCaches()
    {
        const Table table = twoOptimaTable();
        const auto starts = drawStarts(space(), 8, 11, StartDistribution::BitVectors);
        std::vector<std::vector<SearchTrace>> traces;
        std::vector<std::vector<CandidateEvaluation>> ranked;
        for (int threads : {1, 2}) {
            const CountingEvaluator evaluator(table);
            exec::WorkerPool pool(threads);
            QCOMPARE(pool.threadCount(), threads);
            EvaluationCache cache;
            std::atomic<int> finished{0}, computed{0};
            SearchEvents events;
            events.evaluationFinished = [&](int, const CandidateEvaluation&, bool cached) {
                ++finished;
                if (!cached)
                    ++computed;
            };
            SearchRunner runner(evaluator, pool, cache, events);
            traces.push_back(runner.runSearches(starts, options(3, true), {}));
            ranked.push_back(cache.ranked());
            // Each class is evaluated once across all starts, and only the classes the traces
            // looked at.
            std::unordered_set<CanonicalKey, CanonicalKeyHash> seen;
            for (const auto& t : traces.back())
                for (const auto& s : t.steps)
                    seen.insert(s.candidates.begin(), s.candidates.end());
            const auto calls = evaluator.calls();
            QCOMPARE(int(calls.size()), cache.size());
            QCOMPARE(int(seen.size()), cache.size());
            for (const auto& [key, n] : calls) {
                QCOMPARE(n, 1);
                QVERIFY(seen.count(key));
            }
            QCOMPARE(evaluator.total(), cache.size());
            QCOMPARE(computed.load(), cache.size());
            QVERIFY(finished.load() > computed.load()); // later starts hit the cache
            // The runner's traces are the plain algorithm's.
            for (size_t k = 0; k < starts.size(); ++k)
                QVERIFY(
                    sameTrace(traces.back()[k],
                              runLocalSearch(int(k), starts[k], options(3, true), lookup(table))));
        }
        QCOMPARE(traces[0].size(), starts.size());
        for (size_t k = 0; k < starts.size(); ++k)
            QVERIFY2(sameTrace(traces[0][k], traces[1][k]), qPrintable(QString("start %1").arg(k)));
        QCOMPARE(ranked[0].size(), ranked[1].size());
        for (size_t k = 0; k < ranked[0].size(); ++k) {
            QVERIFY(ranked[0][k].key == ranked[1][k].key);
            QCOMPARE(ranked[0][k].wkl, ranked[1][k].wkl);
            if (k > 0)
                QVERIFY(!betterCandidate(ranked[0][k], ranked[0][k - 1]));
        }
    }

    void exhaustiveEvaluatesEveryClassOnce()
    {
        const CountingEvaluator evaluator(unimodalTable());
        exec::WorkerPool pool(2);
        EvaluationCache cache;
        SearchRunner runner(evaluator, pool, cache);
        const auto all = runner.exhaustive(space(), {});
        QCOMPARE(int(all.size()), space().classCount());
        for (size_t k = 0; k < all.size(); ++k)
            QVERIFY(all[k].key == space().classes()[k].key);
        QCOMPARE(evaluator.total(), space().classCount());
        // Again: everything comes from the cache.
        runner.exhaustive(space(), {});
        QCOMPARE(evaluator.total(), space().classCount());
    }

    // The exhaustive walk: every class exactly once, in chains of the given length, and a step
    // to a neighbour wherever the last class has an unvisited one.
    void exhaustiveChainsCoverTheSpaceOnce()
    {
        const auto chains = exhaustiveChains(space(), 16);
        std::unordered_set<CanonicalKey, CanonicalKeyHash> seen;
        size_t total = 0, neighbourSteps = 0, steps = 0;
        for (size_t c = 0; c < chains.size(); ++c) {
            QVERIFY(!chains[c].empty() && chains[c].size() <= 16);
            if (c + 1 < chains.size())
                QCOMPARE(chains[c].size(), size_t(16));
            for (size_t k = 0; k < chains[c].size(); ++k) {
                QVERIFY(seen.insert(canonicalKey(chains[c][k])).second);
                ++total;
                if (k == 0)
                    continue;
                ++steps;
                for (const auto& n : neighbourhood(chains[c][k - 1], space().options()))
                    if (canonicalKey(n) == canonicalKey(chains[c][k])) {
                        ++neighbourSteps;
                        break;
                    }
            }
        }
        QCOMPARE(int(total), space().classCount());
        QVERIFY(neighbourSteps * 10 >= steps * 9); // almost every step is to a neighbour
        const auto again = exhaustiveChains(space(), 16);
        QCOMPARE(again.size(), chains.size());
        for (size_t c = 0; c < chains.size(); ++c)
            QVERIFY(again[c] == chains[c]);
    }

    void drawStartsIsSeeded()
    {
        for (auto dist : {StartDistribution::BitVectors, StartDistribution::Classes}) {
            const auto a = drawStarts(space(), 20, 5, dist);
            const auto b = drawStarts(space(), 20, 5, dist);
            const auto c = drawStarts(space(), 20, 6, dist);
            QCOMPARE(int(a.size()), 20);
            QVERIFY(a == b);
            QVERIFY(a != c);
            int nonCanonical = 0;
            for (const auto& s : a) {
                QVERIFY(isInSpace(s, kOptions));
                nonCanonical += canonicalize(s) == s ? 0 : 1;
                if (dist == StartDistribution::Classes) {
                    const auto index = space().classIndex(canonicalKey(s));
                    QVERIFY(index.has_value());
                    QVERIFY(space().classes()[size_t(*index)].canonical == s);
                }
            }
            if (dist == StartDistribution::BitVectors)
                QVERIFY(nonCanonical > 0); // bit vectors, not class representatives
            else
                QCOMPARE(nonCanonical, 0);
        }
        // A prefix property: more starts extend the list.
        const auto few = drawStarts(space(), 5, 9, StartDistribution::BitVectors);
        const auto many = drawStarts(space(), 12, 9, StartDistribution::BitVectors);
        QVERIFY(std::equal(few.begin(), few.end(), many.begin()));
    }

    void answerPicksBestPassingAndNearTies()
    {
        const auto tieA = makeEvaluation(parse("F(a) & G(!b & c)"), 0.1);
        const auto tieB = makeEvaluation(parse("F(b) & G(a & c)"), 0.1);
        const auto close = makeEvaluation(parse("F(c) & G(a | b)"), 0.1005);
        const auto filtered = makeEvaluation(parse("F(a | b) & G(c)"), 0.01, false);
        const auto far = makeEvaluation(parse("F(a & b) & G(c)"), 0.2);
        QVERIFY(tieA.spec < tieB.spec);
        const std::vector<CandidateEvaluation> all{far, tieB, filtered, close, tieA};
        const Answer answer = answerOf(all, 0.01);
        QVERIFY(answer.best.has_value());
        QCOMPARE(answer.best->spec, tieA.spec); // tie on wKL broken by the spec string
        QCOMPARE(int(answer.nearTies.size()), 3);
        QCOMPARE(answer.nearTies[0].spec, tieA.spec);
        QCOMPARE(answer.nearTies[1].spec, tieB.spec);
        QCOMPARE(answer.nearTies[2].spec, close.spec);
        // Without tolerance only the exact ties remain; with a wide one the far one joins.
        QCOMPARE(int(answerOf(all, 0.0).nearTies.size()), 2);
        QCOMPARE(int(answerOf(all, 1.5).nearTies.size()), 4);
        // The order of the input does not matter.
        const std::vector<CandidateEvaluation> reversed(all.rbegin(), all.rend());
        QCOMPARE(answerOf(reversed, 0.01).best->spec, tieA.spec);
        // Nothing passes: no answer.
        const Answer none = answerOf({filtered}, 0.01);
        QVERIFY(!none.best.has_value());
        QVERIFY(none.nearTies.empty());
        QVERIFY(!answerOf({}, 0.01).best.has_value());
    }

    void exactTwinsAnswerWithTheFewestLiterals()
    {
        // The three-literal formula is better by less than the twin tolerance (relative 1e-8,
        // the reach of the solver's tolerance): the same answer.
        const auto longer = makeEvaluation(parse("F(a & b) & G(!c)"), 0.1);
        const auto shorter = makeEvaluation(parse("F(a) & G(!c)"), 0.1 + 5e-10);
        const auto apart = makeEvaluation(parse("F(b) & G(!c)"), 0.1 + 1e-7);
        const Answer answer = answerOf({apart, longer, shorter}, 0.0);
        QVERIFY(answer.best.has_value());
        QCOMPARE(answer.best->spec, shorter.spec);
        QCOMPARE(literalCount(*answer.best), 2);
        QCOMPARE(int(answer.twins.size()), 2);
        QCOMPARE(answer.twins[0].spec, shorter.spec);
        QCOMPARE(answer.twins[1].spec, longer.spec);
        QCOMPARE(answer.nearTies.front().spec, shorter.spec);
        // Twins of equal length: the canonical string decides, whatever the input order.
        const auto other = makeEvaluation(parse("F(b) & G(!c)"), 0.1);
        const Answer equalLength = answerOf({other, shorter}, 0.0);
        QCOMPARE(equalLength.best->spec, std::min(other.spec, shorter.spec));
        QCOMPARE(answerOf({shorter, other}, 0.0).best->spec, std::min(other.spec, shorter.spec));
        // Without twins the lowest wKL is the answer, alone.
        const Answer single = answerOf({apart, longer}, 0.0);
        QCOMPARE(single.best->spec, longer.spec);
        QCOMPARE(int(single.twins.size()), 1);
    }

    void landscapeOfTheUnimodalTable()
    {
        const Table table = unimodalTable();
        std::vector<CandidateEvaluation> all;
        for (const auto& c : space().classes())
            all.push_back(table.at(c.key));
        const Landscape l = analyseLandscape(space(), all, options(0, true));
        QVERIFY(l.best.has_value());
        QVERIFY(l.best->key == canonicalKey(kTarget));
        QCOMPARE(l.successVectors, 1.0);
        QCOMPARE(l.successClasses, 1.0);
        QCOMPARE(std::int64_t(l.vectorStarts), space().bitVectorCount());
        QCOMPARE(l.classStarts, space().classCount());
        QCOMPARE(int(l.optima.size()), 1);
        QCOMPARE(l.optima[0].vectorStarts, l.vectorStarts);
        QCOMPARE(l.optima[0].classStarts, l.classStarts);
        // Missing classes are refused.
        all.pop_back();
        QVERIFY_THROWS_EXCEPTION(InputError, analyseLandscape(space(), all, options()));
    }

    void landscapeWithTwoOptimaMatchesBruteForce()
    {
        const Table table = twoOptimaTable();
        std::vector<CandidateEvaluation> all;
        for (const auto& c : space().classes())
            all.push_back(table.at(c.key));
        const auto o = options(0, true);
        const auto target = canonicalKey(kTarget);
        const auto local = canonicalKey(localOptimum());
        // Brute force: replay from every bit vector and every class representative.
        int vectorHits = 0, vectorLocal = 0, vectorStarts = 0;
        double evaluated = 0.0;
        for (const auto& s : allVectorStarts()) {
            const SearchTrace t = runLocalSearch(0, s, o, lookup(table));
            ++vectorStarts;
            vectorHits += *t.best == target ? 1 : 0;
            vectorLocal += *t.best == local ? 1 : 0;
            evaluated += t.evaluated;
        }
        int classHits = 0;
        for (const auto& c : space().classes())
            classHits += *runLocalSearch(0, c.canonical, o, lookup(table)).best == target ? 1 : 0;
        QVERIFY(vectorHits > 0 && vectorHits < vectorStarts);
        QCOMPARE(vectorHits + vectorLocal, vectorStarts); // nothing else is a local optimum

        exec::WorkerPool pool(2);
        for (exec::WorkerPool* p : {static_cast<exec::WorkerPool*>(nullptr), &pool}) {
            const Landscape l = analyseLandscape(space(), all, o, p);
            QVERIFY(l.best->key == target);
            QCOMPARE(l.vectorStarts, vectorStarts);
            QVERIFY(l.successVectors > 0.0 && l.successVectors < 1.0);
            QCOMPARE(l.successVectors, double(vectorHits) / vectorStarts);
            QCOMPARE(l.successClasses, double(classHits) / space().classCount());
            QCOMPARE(l.meanEvaluated, evaluated / vectorStarts);
            QCOMPARE(int(l.optima.size()), 2);
            int sum = 0;
            for (const auto& opt : l.optima) {
                sum += opt.vectorStarts;
                if (opt.key == target)
                    QCOMPARE(opt.vectorStarts, vectorHits);
                else
                    QVERIFY(opt.key == local && opt.vectorStarts == vectorLocal && opt.wkl == 0.5);
            }
            QCOMPARE(sum, vectorStarts);
            QVERIFY(l.optima[0].vectorStarts >= l.optima[1].vectorStarts);
        }
        // With the extension step every start escapes again.
        QCOMPARE(analyseLandscape(space(), all, options(3, true)).successVectors, 1.0);
    }
};

QTEST_APPLESS_MAIN(TestSearch)
#include "tst_search.moc"
