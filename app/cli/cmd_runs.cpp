// runs: list the runs of a store, show one, export its tables again without recomputing.
#include "commands.h"
#include "logic/printers.h"
#include "run_common.h"
#include "store/run_compare.h"
#include "store/run_result.h"
#include "store/run_store.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace ltlens::cli {

namespace {

using store::RunResult;

std::string sci(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", v);
    return buf;
}

void list(const store::RunStore& st)
{
    const auto runs = st.runs();
    if (runs.empty()) {
        std::cout << st.file().string() << ": no runs yet\n";
        return;
    }
    std::printf("%4s  %-10s  %-11s  %-20s  %-18s  %6s  %8s  %s\n", "run", "command", "status",
                "started (UTC)", "experiment", "evals", "wall [s]", "best (wKL or gap)");
    for (const auto& r : runs) {
        const std::string best = r.best.empty() ? "-" : r.best + " (" + sci(r.bestWkl) + ")";
        std::printf("%4lld  %-10s  %-11s  %-20s  %-18s  %6d  %8.1f  %s\n",
                    static_cast<long long>(r.id), r.command.c_str(), store::toString(r.status),
                    r.started.c_str(), r.experimentName.c_str(), r.evaluations, r.wallSeconds,
                    best.c_str());
    }
}

void show(const store::RunStore& st, std::int64_t id, int top)
{
    store::RunSummary summary;
    for (const auto& r : st.runs())
        if (r.id == id)
            summary = r;
    const store::RunResult run = st.loadRun(id);
    std::cout << "run " << id << ": " << run.command << " of "
              << run.experiment.value("name", std::string("?")) << ", "
              << store::toString(summary.status) << "\n"
              << "started " << summary.started << ", last update " << summary.updated << ", wall "
              << run.wallSeconds << " s on " << run.threads << " threads\n"
              << "target: " << run.targetDescription << "\n";
    if (run.targetSpec)
        std::cout << "target spec: " << logic::canonicalString(*run.targetSpec, run.predicateNames)
                  << "\n";
    std::cout << "evaluated: " << run.evaluations.size() << " of " << run.spaceClasses
              << " candidates\n";
    if (run.answer.best)
        std::cout << "best: " << run.answer.best->spec << "  " << scoreText(*run.answer.best)
                  << "\n";
    else
        std::cout << "best: none passed the return filter\n";
    for (const auto& t : run.searches) {
        std::string best = "-";
        for (const auto& e : run.evaluations)
            if (t.best && e.key == *t.best)
                best = e.spec + " (" + sci(e.rankedScore()) + ")";
        std::cout << "search " << t.start + 1 << ": " << best << ", " << t.evaluated
                  << " candidates, " << t.steps.size() << " steps\n";
    }
    std::cout << "top " << std::min<size_t>(top, run.evaluations.size()) << ":\n";
    int rank = 0;
    for (const auto& e : run.evaluations) {
        if (++rank > top)
            break;
        std::cout << "  " << rank << "  " << sci(e.rankedScore()) << "  "
                  << (e.passedFilter ? " " : "x") << "  " << e.spec << "\n";
    }
}

std::string percent(const RunResult& run)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f",
                  100.0 * static_cast<double>(run.evaluations.size()) /
                      std::max(1, run.spaceClasses));
    return buf;
}

// Runs side by side: one row per run in the paper's layout, then each pair's agreement.
void compare(const store::RunStore& st, const std::vector<std::int64_t>& ids, bool force)
{
    std::vector<RunResult> runs;
    for (const auto id : ids)
        runs.push_back(st.loadRun(id));
    for (size_t k = 1; k < runs.size(); ++k)
        if (const auto diff = store::experimentDifference(runs[0], runs[k]);
            !diff.empty() && !force)
            throw InputError(st.file().string() + ": runs " + std::to_string(ids[0]) + " and " +
                             std::to_string(ids[k]) + " are not of one experiment: " + diff +
                             " (give --force to compare them anyway)");
    std::cout << "| Run | Explanation | " << store::scoreHeading(runs)
              << " | Searched specs [%] | Plausible | Settings |\n"
                 "|---|---|---|---|---|---|\n";
    for (size_t k = 0; k < runs.size(); ++k) {
        const auto& r = runs[k];
        std::string settings = k == 0 ? "(the first run)" : "";
        for (const auto& d : store::settingDifferences(runs[0], r))
            settings += (settings.empty() ? "" : "; ") + d;
        std::cout << "| " << ids[k] << " | "
                  << (r.answer.best ? logic::toUnicode(r.answer.best->canonical, r.predicateNames)
                                    : std::string("none passed the filter"))
                  << " | " << (r.answer.best ? sci(r.answer.best->rankedScore()) : "-") << " | "
                  << percent(r) << " | " << store::plausibleSet(r).size() << " | "
                  << (settings.empty() ? std::string("none") : settings) << " |\n";
    }
    const auto comparison = store::compareRuns(runs);
    std::cout << "\n| Runs | Common candidates | Kendall's tau | max abs wKL diff. | mean abs wKL "
                 "diff. | answers in each other's plausible sets |\n|---|---|---|---|---|---|\n";
    for (const auto& p : comparison.pairs) {
        char tau[32];
        std::snprintf(tau, sizeof tau, "%.3f", p.tau);
        std::cout << "| " << ids[static_cast<size_t>(p.first)] << " - "
                  << ids[static_cast<size_t>(p.second)] << " | " << p.common << " | "
                  << (std::isnan(p.tau) ? std::string("-") : std::string(tau)) << " | "
                  << sci(p.maxDifference) << " | " << sci(p.meanDifference) << " | "
                  << (p.firstInSecond && p.secondInFirst ? "both"
                      : p.firstInSecond                  ? "first's in second's"
                      : p.secondInFirst                  ? "second's in first's"
                                                         : "neither")
                  << " |\n";
    }
}

} // namespace

Command addRunsCommand(CLI::App& app)
{
    struct Options {
        std::string store;
        std::int64_t run = 0;
        int top = 10;
        std::string out;
        std::vector<std::int64_t> compared;
        bool force = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("runs", "List the runs of a run store, show one, export one");
    cmd->add_option("store", o->store, "run store (.db)")->required();
    auto* showCmd = cmd->add_subcommand("show", "Summary, searches and best candidates of a run");
    showCmd->add_option("run", o->run, "run number (from the list)")->required();
    showCmd->add_option("--top", o->top, "candidates to list")->check(CLI::Range(1, 100000));
    auto* exportCmd = cmd->add_subcommand(
        "export", "Write the run's results.json, CSV, Markdown and LaTeX again");
    exportCmd->add_option("run", o->run, "run number (from the list)")->required();
    exportCmd->add_option("--out", o->out, "output folder")->required();
    auto* compareCmd = cmd->add_subcommand(
        "compare", "Runs of one experiment side by side: answers, plausible sets, rank agreement");
    compareCmd->add_option("runs", o->compared, "two or more run numbers")
        ->required()
        ->expected(2, 1000);
    compareCmd->add_flag("--force", o->force, "compare runs of different experiments");
    return {cmd, [o, showCmd, exportCmd, compareCmd]() {
                if (exportCmd->parsed())
                    requireOutputFolder(o->out);
                store::StoreOptions options;
                options.readOnly = true;
                const store::RunStore st(o->store, options);
                if (compareCmd->parsed()) {
                    compare(st, o->compared, o->force);
                } else if (showCmd->parsed()) {
                    show(st, o->run, o->top);
                } else if (exportCmd->parsed()) {
                    const store::RunResult run = st.loadRun(o->run);
                    store::writeRunFiles(run, o->out);
                    std::cout << "run " << o->run << ": " << run.evaluations.size()
                              << " evaluations and " << run.searches.size()
                              << " searches written to " << o->out << "\n";
                } else {
                    list(st);
                }
                return 0;
            }};
}

} // namespace ltlens::cli
