// search, exhaustive, landscape and evaluate: the commands that run the method.
#include "commands.h"
#include "distributed.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "run/run_pipeline.h"
#include "run_common.h"
#include "search/optimality_gap.h"
#include "search/search_runner.h"
#include "search/start_statistics.h"
#include "stop_signals.h"
#include "store/run_json.h"
#include "store/run_recorder.h"
#include "store/run_result.h"
#include "store/states_csv.h"
#include "util/errors.h"
#include "util/proportion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace ltlens::cli {

namespace {

store::RunResult baseResult(const std::string& command, const Experiment& ex,
                            const search::RunSetup& setup, const logic::ExplanationSpace& space,
                            int threads)
{
    return store::newRunResult(command, ex, setup.targetSpec, setup.targetDescription, space,
                               threads);
}

// How often episodes satisfy the answer's formula, when it was computed; Monte Carlo figures
// carry their 95% Wilson intervals.
void printFidelity(const search::CandidateEvaluation& e)
{
    if (std::isnan(e.targetSatisfaction))
        return;
    const int n = e.fidelityEpisodes;
    const auto figure = [n](double p) {
        char text[64];
        if (n <= 0) {
            std::snprintf(text, sizeof text, "%.1f%%", 100.0 * p);
        } else {
            const auto [lo, hi] = wilsonInterval(p, n);
            std::snprintf(text, sizeof text, "%.1f%% [%.1f, %.1f]", 100.0 * p, 100.0 * lo,
                          100.0 * hi);
        }
        return std::string(text);
    };
    std::cout << "fidelity: episodes satisfy it " << figure(e.targetSatisfaction)
              << " of the time with the target acting, " << figure(e.goalProbability)
              << " with the candidate's policy, " << figure(e.uniformSatisfaction)
              << " with a uniform random policy";
    if (n > 0)
        std::cout << " (" << n << " episodes each, 95% intervals)";
    std::cout << '\n';
}

// Starts whose best is the target's formula, or an exact twin of it (when the target was
// evaluated, so that its wKL is known).
int startsEndingAtTheTarget(const store::RunResult& run)
{
    if (!run.targetSpec)
        return 0;
    const auto key = logic::canonicalKey(*run.targetSpec);
    const auto find = [&](const logic::CanonicalKey& k) -> const search::CandidateEvaluation* {
        for (const auto& e : run.evaluations)
            if (e.key == k)
                return &e;
        return nullptr;
    };
    const auto* target = find(key);
    int hits = 0;
    for (const auto& t : run.searches) {
        if (!t.best)
            continue;
        const auto* best = find(*t.best);
        hits += *t.best == key || (target && best && search::isTwin(*best, *target)) ? 1 : 0;
    }
    return hits;
}

// What the search did, and what its starts say about the answer.
void printStrategy(const store::RunResult& run)
{
    std::cout << "strategy: " << (run.strategy.empty() ? store::strategySummary(run) : run.strategy)
              << "\n";
    if (!run.raceRounds.empty()) {
        for (const auto& r : run.raceRounds)
            std::cout << "  " << r.candidates << " candidates trained for " << r.steps << " steps"
                      << (r.replicates > 1 ? " (" + std::to_string(r.replicates) +
                                                 " replicates each, ranked by the better)"
                                           : std::string())
                      << ", " << r.survivors << " went on\n";
        std::cout << "every class raced: " << run.evaluations.size()
                  << " trained for the full budget, " << run.raceEliminated.size()
                  << " dropped on the way (results.json: race)\n";
        return;
    }
    if (static_cast<int>(run.evaluations.size()) >= run.spaceClasses) {
        std::cout << "every class evaluated: no better formula was missed\n";
        return;
    }
    if (run.searches.empty() || !run.answer.best)
        return;
    const auto s = search::startStatistics(run.searches, run.answer, run.evaluations);
    char line[256];
    std::snprintf(line, sizeof line,
                  "starts: %d of %d ended at the answer; %d end points, %d reached once: a further "
                  "start ends somewhere no start has with probability about %.2f\n",
                  s.atAnswer, static_cast<int>(run.searches.size()), s.endPoints, s.singletons,
                  s.missEstimate);
    std::cout << line;
}

// Whether the answer is the target's formula, or an exact twin of it.
std::string targetVerdict(const store::RunResult& run)
{
    const auto key = logic::canonicalKey(*run.targetSpec);
    if (key == run.answer.best->key)
        return "  (found)";
    for (const auto& t : run.answer.twins)
        if (t.key == key)
            return "  (found: an exact twin of the answer)";
    return "  (not found)";
}

// Under the replicate rule: the candidates not significantly worse than the lowest mean wKL.
void printPlausibleSet(const store::RunResult& run)
{
    const auto& set = run.answer.plausible;
    if (set.rule != search::PlausibleRule::Replicates)
        return;
    const auto& b = *run.answer.best;
    const auto answer = search::replicateSummary(b);
    char line[160];
    std::snprintf(line, sizeof line, "replicates: mean wKL %.3e +- %.1e (s.e., %d replicates)\n",
                  answer.mean, answer.standardError, answer.count);
    std::cout << line;
    std::cout << "plausible set (not worse than the lowest mean by Welch's t, Holm, alpha "
              << search::kPlausibleAlpha << "): " << set.members.size() << " candidates"
              << (set.contains(b.key) ? "" : "; the answer is not among them") << "\n";
    for (const auto& m : set.members) {
        std::snprintf(line, sizeof line, "  %.3e +- %.1e  ", m.replicates.mean,
                      m.replicates.standardError);
        std::cout << line << m.evaluation.spec;
        if (std::isfinite(m.p)) {
            std::snprintf(line, sizeof line, "  (p = %.2f)", m.p);
            std::cout << line;
        }
        std::cout << "\n";
    }
}

// "wkl: 1.234e-02", or "gap: 1.873e-15 (temperature 0.01)".
std::string answerScoreText(const search::CandidateEvaluation& b)
{
    const std::string text = scoreText(b);
    const auto space = text.find(' ');
    return text.substr(0, space) + ":" + text.substr(space);
}

void printAnswer(const store::RunResult& run)
{
    if (!run.answer.best) {
        std::cout << "no candidate passed the return filter\n";
        return;
    }
    const auto& b = *run.answer.best;
    char wkl[32];
    std::cout << "best: " << b.spec << "\n"
              << "      " << logic::toUnicode(b.canonical, run.predicateNames) << "\n"
              << answerScoreText(b) << "  return: " << b.expectedReturn << "\n";
    // At the bound the fit found no temperature at which the target's Q-values predict its
    // actions: the gap then ranks formulas by their termination alone (docs/method.md).
    if (b.rankedByGap && (b.gapTemperature >= search::kMaxGapTemperature * (1.0 - 1e-9) ||
                          b.gapTemperature <= search::kMinGapTemperature * (1.0 + 1e-9)))
        std::cout << "warning: the fitted temperature is at its bound (" << b.gapTemperature
                  << "): the target's actions do not follow its own Q-values under this "
                     "formula, so the gap cannot rank it; compare with evaluation.score = wkl\n";
    printFidelity(b);
    if (run.targetSpec)
        std::cout << "target: " << logic::canonicalString(*run.targetSpec, run.predicateNames)
                  << targetVerdict(run) << "\n";
    if (run.answer.twins.size() > 1) {
        std::cout << "exact twins (the same score to 1e-12; the answer has the fewest literals):\n";
        for (const auto& t : run.answer.twins)
            std::cout << "  " << t.spec << "\n";
    }
    if (run.answer.nearTies.size() > 1) {
        std::cout << "near ties (within tolerance of the best score):\n";
        for (const auto& t : run.answer.nearTies) {
            std::snprintf(wkl, sizeof wkl, "%.3e", t.rankedScore());
            std::cout << "  " << wkl << "  " << t.spec << "\n";
        }
    }
    printPlausibleSet(run);
}

// The store side of a run, when it has one: stored evaluations are re-used, new ones are
// committed as they finish, and the run's status is recorded however it ends.
void keepInStore(run::RunPipeline& pipeline, const std::optional<std::filesystem::path>& file,
                 const Experiment& ex, const RunOptions& options, Progress& progress)
{
    if (!file)
        return;
    pipeline.recordIn(std::make_shared<store::RunStore>(*file),
                      store::evaluationContext(ex, policyOverride(options)));
    const auto& r = *pipeline.recorder();
    progress.line((r.resumed() ? "resuming run " : "run ") + std::to_string(r.runId()) + " in " +
                  file->string() + " (" + std::to_string(r.storedAtStart()) +
                  " stored evaluations of these inputs)");
}

// The run is finished only once its files are in place: a run whose files could not be written
// stays resumable, and the same command writes them from the store.
void writeFilesAndFinish(run::RunPipeline& pipeline, const std::string& out)
{
    try {
        store::writeRunFiles(pipeline.result(), out);
    } catch (...) {
        pipeline.failed();
        throw;
    }
    pipeline.finish();
}

// The exit status after SIGINT/SIGTERM (the pipeline has recorded the run as stopped), with a
// line saying what was kept.
int stopped(const run::RunPipeline& pipeline, const Distribution& job)
{
    std::cerr << "ltlens-cli: stopped after " << pipeline.secondsSoFar() << " s; ";
    if (const auto* r = pipeline.recorder())
        std::cerr << r->computed() << " new evaluations are in " << r->store().file().string()
                  << "; the same command continues the run";
    else
        std::cerr << "nothing was kept (no run store)";
    std::cerr << job.unansweredText() << "\n";
    const int sig = stopSignal();
    return sig ? 128 + sig : 130;
}

// "2 threads", or in a job of several ranks "2 worker threads on 2 ranks".
std::string threadsText(const Distribution& job, int threads)
{
    if (!job.active())
        return std::to_string(threads) + " threads";
    return std::to_string(threads) + " worker threads on " + std::to_string(job.workers()) +
           " ranks";
}

void printOverhead(const Distribution& job)
{
    if (const auto text = job.overheadText(); !text.empty())
        std::cout << text << "\n";
}

void printCounts(const run::RunPipeline& pipeline, int total)
{
    const auto* r = pipeline.recorder();
    if (!r)
        return;
    std::cout << "computed: " << r->computed() << ", from the store: " << total - r->computed()
              << " (" << r->store().file().string() << ", run " << r->runId() << ")\n";
}

} // namespace

Command addSearchCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        StoreChoice store;
        std::string out;
        int starts = 0;
        long long seed = -1;
        bool noExpansion = false;
        bool noExtension = false;
        bool unweighted = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "search", "Multi-start local search for the explanation of the target policy");
    addRunOptions(cmd, o->run);
    addStoreOptions(cmd, o->store, true);
    cmd->add_option("--out", o->out, "output folder")->required();
    cmd->add_option("--starts", o->starts, "number of random starts (default: the experiment's)")
        ->check(CLI::Range(1, 100000));
    cmd->add_option("--seed", o->seed, "seed of the random starts (default: the experiment's)")
        ->check(seedRange());
    cmd->add_flag("--no-expansion", o->noExpansion, "ablation: never evaluate the expansion set");
    cmd->add_flag("--no-extension", o->noExtension, "ablation: N_ext = 0");
    cmd->add_flag("--unweighted", o->unweighted, "ablation: w_i = 1");
    return {cmd, [o]() {
                std::vector<std::string> extra;
                if (o->starts > 0)
                    extra.push_back("search.starts=" + std::to_string(o->starts));
                if (o->seed >= 0)
                    extra.push_back("search.seed=" + std::to_string(o->seed));
                if (o->noExpansion)
                    extra.push_back("search.expansion=false");
                if (o->noExtension)
                    extra.push_back("search.extension_steps=0");
                if (o->unweighted)
                    extra.push_back("evaluation.weighted=false");
                if (isWorkerRank())
                    return serveAsWorker(o->run, extra);
                // Before the search, not after it: its result must have somewhere to go.
                requireOutputFolder(o->out);
                const Experiment ex = loadWithSettings(o->run, extra);
                const auto started = std::chrono::steady_clock::now();
                Distribution job(ex, o->run);
                const auto setup = search::prepareRun(ex, policyOverride(o->run), stopToken());
                warnAboutTarget(setup);
                job.start(setup);
                const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
                const int threads = job.threads(threadCount(o->run));
                exec::WorkerPool pool(job.poolThreads(threads));
                search::EvaluationCache cache;
                Progress progress(o->run.quiet);
                search::SearchEvents events;
                events.evaluationFinished = [&](int, const search::CandidateEvaluation& e,
                                                bool cached) { progress.evaluated(e, cached); };
                events.searchFinished = [&](const search::SearchTrace& t) {
                    std::string line = "search " + std::to_string(t.start + 1) + ": ";
                    if (t.best) {
                        const auto e = cache.find(*t.best);
                        line += e->spec + " (" + scoreText(*e) + ", " +
                                std::to_string(t.evaluated) + " candidates)";
                    } else {
                        line += "no candidate passed the filter";
                    }
                    progress.line(line);
                };
                run::RunPipeline pipeline("search", ex, setup, space, threads, cache, started);
                // The traces are those of one start after another; a neighbourhood's slowest
                // candidate no longer leaves the other threads idle (docs/performance.md, "MPI").
                pipeline.runStartsSideBySide(true);
                keepInStore(pipeline, storeFile(o->store, o->out), ex, o->run, progress);
                try {
                    pipeline.execute(job.evaluator(*setup.evaluator), pool, events, stopToken());
                } catch (const Cancelled&) {
                    return stopped(pipeline, job);
                }
                writeFilesAndFinish(pipeline, o->out);
                const store::RunResult& run = pipeline.result();
                printAnswer(run);
                const int hits = startsEndingAtTheTarget(run);
                if (!run.raceRounds.empty()) {
                    // Racing scores every class, most of them at fractions of the budget.
                    printStrategy(run);
                    if (const auto* r = pipeline.recorder())
                        std::cout << "race phases computed: " << run.racePhasesComputed
                                  << ", from the store: " << run.racePhasesRecalled << " ("
                                  << r->store().file().string() << ", run " << r->runId() << ")\n";
                    std::cout << "wall: " << run.wallSeconds << " s on "
                              << threadsText(job, threads) << "; results in " << o->out << "\n";
                    printOverhead(job);
                    return 0;
                }
                std::cout << "evaluated: " << cache.size() << " of " << space.classCount()
                          << " candidates (" << 100.0 * cache.size() / space.classCount() << "%)\n";
                printCounts(pipeline, cache.size());
                if (run.targetSpec)
                    std::cout << "starts ending at the target or an exact twin of it: " << hits
                              << " of " << run.searches.size() << "\n";
                printStrategy(run);
                std::cout << "wall: " << run.wallSeconds << " s on " << threadsText(job, threads)
                          << "; results in " << o->out << "\n";
                printOverhead(job);
                return 0;
            }};
}

namespace {

// Throws StopRequested after SIGINT/SIGTERM, once the run is recorded as stopped.
struct StopRequested {
    int exitStatus;
};

// An exhaustive run's record, and how its wall line names the threads it ran on.
struct ExhaustiveRun {
    store::RunResult run;
    std::string threads;  // "2 threads", "2 worker threads on 2 ranks"
    std::string overhead; // Distribution::overheadText
};

ExhaustiveRun runExhaustive(const RunOptions& options, const StoreChoice& storeChoice,
                            const std::string& command, const std::string& out)
{
    requireOutputFolder(out);
    const Experiment ex = loadWithSettings(options);
    const auto started = std::chrono::steady_clock::now();
    Distribution job(ex, options);
    const auto setup = search::prepareRun(ex, policyOverride(options), stopToken());
    warnAboutTarget(setup);
    job.start(setup);
    const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
    const int threads = job.threads(threadCount(options));
    exec::WorkerPool pool(job.poolThreads(threads));
    search::EvaluationCache cache;
    Progress progress(options.quiet);
    progress.setTotal(space.classCount());
    search::SearchEvents events;
    events.evaluationFinished = [&](int, const search::CandidateEvaluation& e, bool cached) {
        progress.evaluated(e, cached);
    };
    run::RunPipeline pipeline(command, ex, setup, space, threads, cache, started);
    keepInStore(pipeline, storeFile(storeChoice, out), ex, options, progress);
    try {
        pipeline.execute(job.evaluator(*setup.evaluator), pool, events, stopToken(),
                         [&](const std::string& text) { progress.line(text); });
    } catch (const Cancelled&) {
        throw StopRequested{stopped(pipeline, job)};
    }
    writeFilesAndFinish(pipeline, out);
    printCounts(pipeline, cache.size());
    return {pipeline.result(), threadsText(job, threads), job.overheadText()};
}

void printRank(const store::RunResult& run)
{
    if (!run.targetSpec)
        return;
    const auto key = logic::canonicalKey(*run.targetSpec);
    const auto target = std::find_if(run.evaluations.begin(), run.evaluations.end(),
                                     [&](const auto& e) { return e.key == key; });
    if (target == run.evaluations.end())
        return;
    if (!target->passedFilter) {
        std::cout << "target rank: none (its return " << target->expectedReturn
                  << " does not pass the return filter)\n";
        return;
    }
    // Exact twins share a rank: one more than the candidates that are better by more than that.
    int better = 0;
    for (const auto& e : run.evaluations)
        better += e.rankedScore() < target->rankedScore() && !search::isTwin(e, *target) ? 1 : 0;
    std::cout << "target rank: " << better + 1 << " of " << run.evaluations.size() << "\n";
}

} // namespace

Command addExhaustiveCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        StoreChoice store;
        std::string out;
    };
    auto o = std::make_shared<Options>();
    auto* cmd =
        app.add_subcommand("exhaustive", "Evaluate every candidate of the space and rank them");
    addRunOptions(cmd, o->run);
    addStoreOptions(cmd, o->store, true);
    cmd->add_option("--out", o->out, "output folder")->required();
    return {cmd, [o]() {
                if (isWorkerRank())
                    return serveAsWorker(o->run, {});
                ExhaustiveRun done;
                try {
                    done = runExhaustive(o->run, o->store, "exhaustive", o->out);
                } catch (const StopRequested& s) {
                    return s.exitStatus;
                }
                const store::RunResult& run = done.run;
                printAnswer(run);
                printRank(run);
                std::cout << "wall: " << run.wallSeconds << " s on " << done.threads
                          << "; results in " << o->out << "\n";
                if (!done.overhead.empty())
                    std::cout << done.overhead << "\n";
                return 0;
            }};
}

Command addLandscapeCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        StoreChoice store;
        std::string out;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand(
        "landscape", "Evaluate every candidate, then replay the greedy search from every start");
    addRunOptions(cmd, o->run);
    addStoreOptions(cmd, o->store, true);
    cmd->add_option("--out", o->out, "output folder")->required();
    return {cmd, [o]() {
                if (isWorkerRank())
                    return serveAsWorker(o->run, {});
                ExhaustiveRun done;
                try {
                    done = runExhaustive(o->run, o->store, "landscape", o->out);
                } catch (const StopRequested& s) {
                    return s.exitStatus;
                }
                const store::RunResult& run = done.run;
                printAnswer(run);
                printRank(run);
                const auto& l = *run.landscape;
                std::cout << "single-start success: " << l.successVectors
                          << " (uniform bit-vector starts, " << l.vectorStarts << "), "
                          << l.successClasses << " (uniform class starts, " << l.classStarts
                          << ")\n"
                          << "mean candidates per start: " << l.meanEvaluated << "\n"
                          << "ends of single starts (most frequent first):\n";
                int shown = 0;
                for (const auto& opt : l.optima) {
                    if (++shown > 10)
                        break;
                    char wkl[32];
                    std::snprintf(wkl, sizeof wkl, "%.3e", opt.wkl);
                    std::cout << "  " << double(opt.vectorStarts) / l.vectorStarts << "  " << wkl
                              << "  " << opt.spec << "\n";
                }
                std::cout << "wall: " << run.wallSeconds << " s on " << done.threads
                          << "; results in " << o->out << "\n";
                if (!done.overhead.empty())
                    std::cout << done.overhead << "\n";
                return 0;
            }};
}

Command addEvaluateCommand(CLI::App& app)
{
    struct Options {
        RunOptions run;
        StoreChoice store;
        std::string spec;
        std::string states;
        bool json = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("evaluate", "Evaluate one candidate against the target policy");
    addRunOptions(cmd, o->run);
    addStoreOptions(cmd, o->store, false);
    cmd->add_option("--spec", o->spec, "the candidate formula")->required();
    cmd->add_option("--states", o->states,
                    "also write the per-state numbers behind the wKL (weights, KL, robustness, "
                    "both action distributions) to this CSV file");
    cmd->add_flag("--json", o->json, "print JSON");
    return {
        cmd, [o]() {
            const Experiment ex = loadWithSettings(o->run);
            logic::Explanation e;
            try {
                e = logic::parseExplanation(o->spec, ex.predicates);
            } catch (const logic::ParseError& err) {
                throw InputError(std::string("--spec: ") + err.what());
            }
            if (!logic::isInSpace(e, ex.spaceOptions()) &&
                !(ex.search.unusedPredicates || e.isValid()))
                throw InputError("--spec: not a valid explanation (each part needs a predicate)");
            // Before the evaluation (an RL candidate trains for a minute or more), not after.
            if (!o->states.empty())
                requireWritable(o->states, "--states");
            const auto setup = search::prepareRun(ex, policyOverride(o->run), stopToken());
            warnAboutTarget(setup);
            const auto& names = ex.predicates.names();
            // The breakdown scores the candidate as it goes: one training, not two.
            auto compute = [&](std::optional<search::StateBreakdown>& breakdown) {
                if (o->states.empty())
                    return setup.evaluator->evaluate(e, stopToken());
                breakdown = setup.evaluator->breakdown(e, stopToken());
                return breakdown->evaluation ? *breakdown->evaluation
                                             : setup.evaluator->evaluate(e, stopToken());
            };
            auto writeStates = [&](const std::optional<search::StateBreakdown>& breakdown) {
                if (breakdown)
                    store::writeStatesCsv(
                        *breakdown, search::stateCaptions(setup, static_cast<int>(names.size())),
                        names, o->states);
            };
            search::CandidateEvaluation r;
            std::optional<search::StateBreakdown> breakdown;
            bool fromStore = false;
            if (const auto file = storeFile(o->store)) {
                // The same record as a one-candidate run, so `runs` lists it.
                const logic::ExplanationSpace space(ex.spaceOptions(), names);
                auto base = baseResult("evaluate", ex, setup, space, 1);
                auto st = std::make_shared<store::RunStore>(*file);
                const auto context = store::evaluationContext(ex, policyOverride(o->run));
                const auto stored = st->evaluations(context, base.predicateNames);
                const auto key = logic::canonicalKey(e);
                const auto hit = stored.find(key);
                const auto run = st->beginRun(
                    base, context,
                    store::runHash("evaluate:" + logic::canonicalString(e, base.predicateNames), ex,
                                   context));
                if (!o->states.empty())
                    breakdown = st->breakdown(context, key);
                if (hit != stored.end() && (o->states.empty() || breakdown)) {
                    r = hit->second;
                    fromStore = true;
                    st->linkEvaluations(run.id, context, {r.key});
                } else {
                    r = compute(breakdown);
                    if (hit == stored.end())
                        st->addEvaluation(run.id, context, r, base.predicateNames);
                    else
                        st->linkEvaluations(run.id, context, {r.key});
                    if (breakdown)
                        st->saveBreakdown(context, key, *breakdown);
                }
                // Finished once its states file is in place, like the runs' result files.
                writeStates(breakdown);
                st->finishRun(run.id, store::RunStatus::Finished, r.seconds);
            } else {
                r = compute(breakdown);
                writeStates(breakdown);
            }
            nlohmann::json j = {
                {"spec", r.spec},
                {"unicode", logic::toUnicode(r.canonical, ex.predicates.names())},
                {"english", logic::toEnglish(r.canonical, ex.predicates)},
                {"wkl", std::isnan(r.wkl) ? nlohmann::json() : nlohmann::json(r.wkl)},
                {"utility", r.utility},
                {"return", r.expectedReturn},
                {"goal_probability", r.goalProbability},
                {"trap_probability", r.trapProbability},
                {"mean_length", r.meanLength},
                {"passed_filter", r.passedFilter},
                {"entropy", r.entropy},
                {"evaluated_states", r.evaluatedStates},
                {"sweeps", r.sweeps},
                {"converged", r.converged},
                {"seconds", r.seconds},
                {"from_store", fromStore},
                {"target", setup.targetDescription}};
            store::addReplicates(j, r);
            if (r.rankedByGap) {
                j["gap"] = r.gap;
                j["gap_temperature"] = r.gapTemperature;
            }
            if (!std::isnan(r.targetSatisfaction)) {
                j["target_satisfaction"] = r.targetSatisfaction;
                j["uniform_satisfaction"] = r.uniformSatisfaction;
                if (r.fidelityEpisodes > 0)
                    j["fidelity_episodes"] = r.fidelityEpisodes;
            }
            if (o->json) {
                std::cout << j.dump(2) << "\n";
                return 0;
            }
            for (auto it = j.begin(); it != j.end(); ++it)
                std::cout << it.key() << ": "
                          << (it->is_string() ? it->get<std::string>() : it->dump()) << "\n";
            return 0;
        }};
}

} // namespace ltlens::cli
