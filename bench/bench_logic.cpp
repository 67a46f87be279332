// Benchmarks of the logic core: space enumeration, neighbourhoods, robustness, and the parser
// on hostile input (the target: 10^6 nested parentheses refused in < 1 s).
#include "automaton/fspa.h"
#include "logic/parser.h"
#include "logic/space.h"

#include <benchmark/benchmark.h>

using namespace ltlens::logic;

namespace {
std::vector<std::string> names(int n)
{
    std::vector<std::string> out;
    for (int i = 0; i < n; ++i)
        out.push_back("p" + std::to_string(i));
    return out;
}
} // namespace

static void BM_SpaceEnumeration(benchmark::State& state)
{
    const int n = static_cast<int>(state.range(0));
    for (auto _ : state) {
        ExplanationSpace space({n, true, false}, names(n));
        benchmark::DoNotOptimize(space.classCount());
    }
}
BENCHMARK(BM_SpaceEnumeration)->Arg(3)->Arg(4)->Arg(5)->Unit(benchmark::kMillisecond);

static void BM_Neighbourhood(benchmark::State& state)
{
    const SpaceOptions o{4, true, false};
    const ExplanationSpace space(o, names(4));
    size_t k = 0;
    for (auto _ : state) {
        const auto& c = space.classes()[k++ % space.classes().size()];
        benchmark::DoNotOptimize(neighbourhood(c.canonical, o).size());
    }
}
BENCHMARK(BM_Neighbourhood);

static void BM_FspaStep(benchmark::State& state)
{
    const ExplanationSpace space({4, true, false}, names(4));
    const ltlens::automaton::Fspa fspa(space.classes()[100].canonical);
    std::vector<double> rho{0.5, -0.25, 1.0, -1.0};
    for (auto _ : state) {
        rho[0] = -rho[0];
        benchmark::DoNotOptimize(fspa.step(ltlens::automaton::Fspa::kPending, rho));
    }
}
BENCHMARK(BM_FspaStep);

// Parses `text` and counts the refusals (each case below is refused or parsed, never crashes).
static void parseHostile(benchmark::State& state, const std::string& text)
{
    const auto predicates = PredicateSet::fromNames({"a", "b"});
    int refused = 0;
    for (auto _ : state) {
        try {
            benchmark::DoNotOptimize(parseExplanation(text, predicates));
        } catch (const ParseError&) {
            ++refused;
        }
    }
    state.counters["refused"] = refused == state.iterations() ? 1 : 0;
}

static void BM_ParseMillionParentheses(benchmark::State& state)
{
    parseHostile(state, "F(" + std::string(500000, '(') + "a" + std::string(500000, ')') + ") & G(b)");
}
BENCHMARK(BM_ParseMillionParentheses)->Unit(benchmark::kMillisecond);

static void BM_ParseDeepWithinTheLength(benchmark::State& state)
{
    parseHostile(state, "F(" + std::string(8000, '(') + "a" + std::string(8000, ')') + ") & G(b)");
}
BENCHMARK(BM_ParseDeepWithinTheLength)->Unit(benchmark::kMillisecond);

static void BM_ParseNegationRun(benchmark::State& state)
{
    parseHostile(state, "F(" + std::string(16001, '!') + "a) & G(b)");
}
BENCHMARK(BM_ParseNegationRun)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
