// `ltlens-cli bench`: the speed and memory figures of docs/performance.md, measured on this
// machine. Benchmarks, not tests: nothing here passes or fails.
#include "commands.h"
#include "logic/parser.h"
#include "logic/space.h"
#include "run_common.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>

#include <sys/resource.h>

namespace ltlens::cli {

namespace {

double percentile(std::vector<double> v, double q)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const auto k = static_cast<size_t>(std::min<double>(
        static_cast<double>(v.size() - 1), q * static_cast<double>(v.size() - 1) + 0.5));
    return v[k];
}

double mean(const std::vector<double>& v)
{
    double sum = 0.0;
    for (double x : v)
        sum += x;
    return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

double peakRssMb()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// The sample on three evaluators built in this process, candidate by candidate in turn, so that
// the ratios compare runs on the same machine at the same time. Twins are not shared: every
// candidate is solved.
void compareKernels(const RunOptions& run, const logic::ExplanationSpace& space,
                    const std::vector<int>& order)
{
    const std::vector<std::string> common{"learner.share_twins=false"};
    const std::vector<std::pair<const char*, std::vector<std::string>>> variants{
        {"scalar, cold", {"learner.kernels=scalar"}},
        {"vectorised, cold", {}},
        {"vectorised, warm from a neighbour", {"learner.warm_start=true"}}};
    std::vector<search::RunSetup> setups;
    for (const auto& [name, extra] : variants) {
        auto settings = common;
        settings.insert(settings.end(), extra.begin(), extra.end());
        setups.push_back(
            search::prepareRun(loadWithSettings(run, settings), policyOverride(run), stopToken()));
    }
    std::vector<std::vector<double>> total(variants.size()), sweeps(variants.size());
    std::vector<double> worstWkl(variants.size(), 0.0);
    for (int idx : order) {
        const auto& e = space.classes()[static_cast<size_t>(idx)].canonical;
        double coldWkl = 0.0;
        for (size_t v = 0; v < variants.size(); ++v) {
            search::SolverStatePtr from;
            if (v == 2) // the neighbour's solve is not timed
                setups[v].evaluator->evaluateFrom(logic::neighbourhood(e, space.options()).front(),
                                                  nullptr, &from);
            const auto r = setups[v].evaluator->evaluateFrom(e, from, nullptr);
            total[v].push_back(r.seconds * 1e3);
            sweeps[v].push_back(r.sweeps);
            if (v == 0)
                coldWkl = r.wkl;
            worstWkl[v] = std::max(worstWkl[v], std::abs(r.wkl - coldWkl));
        }
    }
    for (size_t v = 0; v < variants.size(); ++v)
        std::printf("  %-34s median %6.2f ms, p95 %6.1f ms, mean %6.2f ms; sweeps median %.0f, "
                    "total %.0f; wKL at most %.2g from the first\n",
                    variants[v].first, percentile(total[v], 0.5), percentile(total[v], 0.95),
                    mean(total[v]), percentile(sweeps[v], 0.5),
                    mean(sweeps[v]) * static_cast<double>(total[v].size()), worstWkl[v]);
    std::printf("  scalar / vectorised: median %.2fx, p95 %.2fx, mean %.2fx\n",
                percentile(total[0], 0.5) / percentile(total[1], 0.5),
                percentile(total[0], 0.95) / percentile(total[1], 0.95),
                mean(total[0]) / mean(total[1]));
}

} // namespace

Command addBenchCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        int candidates = 200;
        bool skipExhaustive = false;
        bool compare = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "bench", "Measure per-candidate time, search and exhaustive wall time, peak memory");
    addRunOptions(cmd, o->run);
    cmd->add_option("--candidates", o->candidates, "single-thread sample size")
        ->check(CLI::Range(1, 100000));
    cmd->add_flag("--skip-exhaustive", o->skipExhaustive, "do not time the exhaustive run");
    cmd->add_flag("--compare", o->compare,
                  "time the sample side by side: scalar kernels, vectorised kernels, and "
                  "vectorised with a warm start from a neighbour (twins not shared)");
    return {
        cmd, [o]() {
            const Experiment ex = loadWithSettings(o->run);
            if (!ex.environment.exact())
                throw InputError(o->run.experiment +
                                 ": environment.type: bench times exact "
                                 "candidates, and " +
                                 ex.environment.name() + " has no exact model (see bench-env)");
            const double t0 = now();
            // The sample times solves: no twin copies another's numbers there.
            const auto setup =
                search::prepareRun(loadWithSettings(o->run, {"learner.share_twins=false"}),
                                   policyOverride(o->run), stopToken());
            const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
            std::printf("setup (model, product arrays, target on %d states): %.3f s\n",
                        setup.stateCount, now() - t0);

            // One thread: a seeded sample of classes.
            std::mt19937_64 rng(7);
            std::vector<int> order(static_cast<size_t>(space.classCount()));
            for (size_t k = 0; k < order.size(); ++k)
                order[k] = static_cast<int>(k);
            std::shuffle(order.begin(), order.end(), rng);
            order.resize(std::min<size_t>(order.size(), static_cast<size_t>(o->candidates)));
            std::vector<double> total, solve, ret, kl, sweeps;
            for (int idx : order) {
                const auto r =
                    setup.evaluator->evaluate(space.classes()[static_cast<size_t>(idx)].canonical);
                total.push_back(r.seconds * 1e3);
                solve.push_back(r.solveSeconds * 1e3);
                ret.push_back(r.returnSeconds * 1e3);
                kl.push_back(r.klSeconds * 1e3);
                sweeps.push_back(r.sweeps);
            }
            if (o->compare)
                compareKernels(o->run, space, order);
            std::printf(
                "one candidate, 1 thread, %zu classes: median %.1f ms, p95 %.1f ms, max %.1f ms\n",
                total.size(), percentile(total, 0.5), percentile(total, 0.95),
                percentile(total, 1.0));
            std::printf("  phases (median): solve %.1f ms, exact return %.1f ms, wKL %.1f ms; "
                        "sweeps median %.0f, max %.0f\n",
                        percentile(solve, 0.5), percentile(ret, 0.5), percentile(kl, 0.5),
                        percentile(sweeps, 0.5), percentile(sweeps, 1.0));
            std::printf("  phases (mean): solve %.1f ms, exact return %.1f ms, wKL %.1f ms\n",
                        mean(solve), mean(ret), mean(kl));

            const int threads = threadCount(o->run);
            // A fresh evaluator for each timing, so that no twin solved before is copied.
            const auto fresh = [&] {
                return search::prepareRun(ex, policyOverride(o->run), stopToken());
            };
            {
                const auto searchSetup = fresh();
                exec::WorkerPool pool(threads);
                search::EvaluationCache cache;
                search::SearchRunner runner(*searchSetup.evaluator, pool, cache);
                const auto starts = search::drawStarts(space, ex.search.starts, ex.search.seed,
                                                       ex.search.startDistribution);
                const double s0 = now();
                runner.runSearches(starts, search::localSearchOptions(ex), {});
                std::printf("search, %d starts, %d threads: %.2f s wall, %d candidates evaluated\n",
                            ex.search.starts, threads, now() - s0, cache.size());
            }
            if (!o->skipExhaustive) {
                const auto exhaustiveSetup = fresh();
                exec::WorkerPool pool(threads);
                search::EvaluationCache cache;
                search::SearchRunner runner(*exhaustiveSetup.evaluator, pool, cache);
                const double e0 = now();
                runner.exhaustive(space, {});
                std::printf("exhaustive, %d candidates, %d threads: %.2f s wall\n",
                            space.classCount(), threads, now() - e0);
            }
            std::printf("peak memory (RSS): %.0f MB\n", peakRssMb());
            return 0;
        }};
}

} // namespace ltlens::cli
