// Capture-the-flag hot paths: one soft Bellman backup, one full candidate evaluation.
#include "env/ctf/ctf_setup.h"
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "logic/space.h"
#include "search/exact_evaluator.h"
#include "search/learner_factory.h"

#include <benchmark/benchmark.h>

namespace {

const ltlens::search::CtfSetup& setup()
{
    static const auto s = [] {
        auto ex = ltlens::loadExperiment(LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json");
        return ltlens::search::prepareCtf(ex);
    }();
    return s;
}

const ltlens::Experiment& experiment()
{
    static const auto ex =
        ltlens::loadExperiment(LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json");
    return ex;
}

} // namespace

static void BM_CtfBackup(benchmark::State& state)
{
    const auto& s = setup();
    const auto e = ltlens::logic::parseExplanation(
        "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)", experiment().predicates);
    const auto labels = s.product->label(e, experiment().reward);
    Eigen::VectorXd v = Eigen::VectorXd::Zero(s.product->stateCount());
    Eigen::MatrixXd q;
    for (auto _ : state) {
        s.product->qValues(labels, 0.99, v, q);
        benchmark::DoNotOptimize(q.data());
    }
}
BENCHMARK(BM_CtfBackup)->Unit(benchmark::kMicrosecond);

static void BM_CtfLabel(benchmark::State& state)
{
    const auto& s = setup();
    const auto e = ltlens::logic::parseExplanation(
        "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)", experiment().predicates);
    for (auto _ : state)
        benchmark::DoNotOptimize(s.product->label(e, experiment().reward).reward.data());
}
BENCHMARK(BM_CtfLabel)->Unit(benchmark::kMicrosecond);

// The soft backup alone (log-sum-exp over 18,432 x 5 Q values), on both kernel paths:
// argument 0 vectorised, 1 scalar.
static void BM_CtfSoftBackup(benchmark::State& state)
{
    const auto& s = setup();
    const auto e = ltlens::logic::parseExplanation(
        "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)", experiment().predicates);
    const auto labels = s.product->label(e, experiment().reward);
    const auto config = ltlens::search::softViConfig(experiment().learner);
    const Eigen::VectorXd v = s.product->solve(labels, config).values;
    Eigen::MatrixXd q;
    s.product->qValues(labels, 0.99, v, q);
    const auto kernels =
        state.range(0) == 0 ? ltlens::learn::Kernels::Vectorised : ltlens::learn::Kernels::Scalar;
    Eigen::VectorXd out;
    Eigen::ArrayXd lse, scratch;
    for (auto _ : state) {
        ltlens::learn::softBackup(q, config.temperature, out, nullptr, lse, scratch, kernels);
        benchmark::DoNotOptimize(out.data());
    }
}
BENCHMARK(BM_CtfSoftBackup)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The paper's target solved from zero: sweeps are reported as a counter.
static void BM_CtfSolveTarget(benchmark::State& state)
{
    const auto& s = setup();
    const auto e = ltlens::logic::parseExplanation(
        "F(psi_ba_rf & !psi_ra_bf) & G(!psi_ba_ra | psi_ba_bt)", experiment().predicates);
    const auto labels = s.product->label(e, experiment().reward);
    const auto config = ltlens::search::softViConfig(experiment().learner);
    int sweeps = 0;
    for (auto _ : state)
        sweeps = s.product->solve(labels, config).stats.iterations;
    state.counters["sweeps"] = sweeps;
    state.counters["us_per_sweep"] = benchmark::Counter(
        static_cast<double>(sweeps) * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_CtfSolveTarget)->Unit(benchmark::kMillisecond);

static void BM_CtfCandidate(benchmark::State& state)
{
    const auto& s = setup();
    const ltlens::logic::ExplanationSpace space(experiment().spaceOptions(),
                                                experiment().predicates.names());
    size_t k = 0;
    for (auto _ : state) {
        const auto& c = space.classes()[(k++ * 97) % space.classes().size()];
        benchmark::DoNotOptimize(s.evaluator->evaluate(c.canonical).wkl);
    }
}
BENCHMARK(BM_CtfCandidate)->Unit(benchmark::kMillisecond)->Iterations(100);

BENCHMARK_MAIN();
