// runs: list the runs of a store, show one, export its tables again without recomputing.
#include "commands.h"
#include "logic/printers.h"
#include "run_common.h"
#include "store/run_result.h"
#include "store/run_store.h"
#include "util/errors.h"

#include <cstdio>
#include <iostream>

namespace ltlens::cli {

namespace {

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
                "started (UTC)", "experiment", "evals", "wall [s]", "best (wKL)");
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
        std::cout << "best: " << run.answer.best->spec << "  wkl " << sci(run.answer.best->wkl)
                  << "\n";
    else
        std::cout << "best: none passed the return filter\n";
    for (const auto& t : run.searches) {
        std::string best = "-";
        for (const auto& e : run.evaluations)
            if (t.best && e.key == *t.best)
                best = e.spec + " (" + sci(e.wkl) + ")";
        std::cout << "search " << t.start + 1 << ": " << best << ", " << t.evaluated
                  << " candidates, " << t.steps.size() << " steps\n";
    }
    std::cout << "top " << std::min<size_t>(top, run.evaluations.size()) << ":\n";
    int rank = 0;
    for (const auto& e : run.evaluations) {
        if (++rank > top)
            break;
        std::cout << "  " << rank << "  " << sci(e.wkl) << "  " << (e.passedFilter ? " " : "x")
                  << "  " << e.spec << "\n";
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
    return {cmd, [o, showCmd, exportCmd]() {
                if (exportCmd->parsed())
                    requireOutputFolder(o->out);
                store::StoreOptions options;
                options.readOnly = true;
                const store::RunStore st(o->store, options);
                if (showCmd->parsed()) {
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
