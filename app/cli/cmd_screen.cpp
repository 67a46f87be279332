// screen: every class ranked by behavioural fidelity against a uniform random policy, before
// any training (docs/cli.md).
#include "commands.h"
#include "exec/worker_pool.h"
#include "run_common.h"
#include "search/exact_evaluator.h"
#include "search/screen.h"
#include "stop_signals.h"
#include "store/csv.h"
#include "util/errors.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

namespace ltlens::cli {

namespace {

void writeScreenCsv(const std::vector<search::ScreenRow>& rows, const std::string& file)
{
    std::ofstream out(file);
    out << "rank,spec,canonical,literals,target_satisfaction,uniform_satisfaction,lift\n";
    int rank = 0;
    for (const auto& r : rows)
        out << ++rank << ',' << store::csvField(r.spec) << ',' << r.key.toHex() << ',' << r.literals
            << ',' << store::csvNumber(r.targetSatisfaction) << ','
            << store::csvNumber(r.uniformSatisfaction) << ',' << store::csvNumber(r.lift()) << '\n';
    if (!out.flush())
        throw InputError(file + ": cannot be written");
}

} // namespace

Command addScreenCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        int top = 20;
        std::string csv;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "screen", "Rank every candidate by how much more often the target's episodes satisfy it "
                  "than a random policy's (no training)");
    addRunOptions(cmd, o->run);
    cmd->add_option("--top", o->top, "rows to print (all are written with --csv)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--csv", o->csv, "write every class's figures to this CSV file");
    return {
        cmd, [o]() {
            const auto start = std::chrono::steady_clock::now();
            const Experiment ex = loadWithSettings(o->run);
            if (!ex.environment.exact() && !ex.evaluation.fidelity)
                throw InputError(o->run.experiment + ": evaluation.fidelity: screen on " +
                                 ex.environment.name() +
                                 " needs the fidelity episodes (set it to true)");
            if (!o->csv.empty())
                requireWritable(o->csv, "--csv");
            const auto setup = search::prepareRun(ex, policyOverride(o->run), stopToken());
            warnAboutTarget(setup);
            const auto& names = ex.predicates.names();
            const logic::ExplanationSpace space(ex.spaceOptions(), names);
            exec::WorkerPool pool(threadCount(o->run));
            auto [rows, how] = search::screen(*setup.evaluator, ex, space, pool);
            if (!o->csv.empty())
                writeScreenCsv(rows, o->csv);
            std::printf("%4s  %7s  %7s  %7s  %s\n", "rank", "target", "random", "lift", "formula");
            for (size_t i = 0; i < rows.size() && static_cast<int>(i) < o->top; ++i)
                std::printf("%4zu  %6.1f%%  %6.1f%%  %+7.3f  %s\n", i + 1,
                            100.0 * rows[i].targetSatisfaction, 100.0 * rows[i].uniformSatisfaction,
                            rows[i].lift(), rows[i].spec.c_str());
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::printf("%d classes screened in %.2f s on %d threads (%s; target: %s)\n",
                        space.classCount(), seconds, threadCount(o->run), how.c_str(),
                        setup.targetDescription.c_str());
            return 0;
        }};
}

} // namespace ltlens::cli
