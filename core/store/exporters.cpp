#include "csv.h"
#include "logic/printers.h"
#include "run_json.h"
#include "run_result.h"
#include "search/start_statistics.h"
#include "util/atomic_file.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <unordered_map>

namespace ltlens::store {

using nlohmann::json;
using search::CandidateEvaluation;

std::string scientific(double v, int digits)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*e", digits, v);
    return buf;
}

std::string latexScientific(double v, int digits)
{
    if (v == 0.0)
        return "$0.00$";
    // Mantissa and exponent as printf rounds them, so that rounding can carry into the exponent
    // (9.999e-3 is 1.00e-02, not 10.00e-03).
    const std::string sci = scientific(v, digits);
    const auto e = sci.find('e');
    if (e == std::string::npos)
        return "$" + sci + "$"; // inf, nan
    const int exponent = std::stoi(sci.substr(e + 1));
    const std::string mantissa = sci.substr(0, e);
    if (exponent == 0)
        return "$" + mantissa + "$";
    return "$" + mantissa + "\\times10^{" + std::to_string(exponent) + "}$";
}

bool rankedByGap(const RunResult& run)
{
    const auto e = run.experiment.find("evaluation");
    return e != run.experiment.end() && e->is_object() &&
           e->value("score", std::string()) == "optimality-gap";
}

std::string scoreHeading(const RunResult& run, bool latex)
{
    if (rankedByGap(run))
        return latex ? "Opt. gap [-]" : "Opt. gap";
    return latex ? "wKL div. [-]" : "wKL div.";
}

std::string scoreHeading(const std::vector<RunResult>& runs)
{
    std::string heading;
    for (const auto& r : runs) {
        const std::string h = scoreHeading(r, false);
        if (!heading.empty() && h != heading)
            return "wKL div. or opt. gap";
        heading = h;
    }
    return heading.empty() ? std::string("wKL div.") : heading;
}

namespace {

using Index =
    std::unordered_map<logic::CanonicalKey, const CandidateEvaluation*, logic::CanonicalKeyHash>;

Index indexOf(const RunResult& run)
{
    Index index;
    for (const auto& e : run.evaluations)
        index.emplace(e.key, &e);
    return index;
}

bool isTarget(const RunResult& run, const logic::CanonicalKey& key)
{
    return run.targetSpec && logic::canonicalKey(*run.targetSpec) == key;
}

double percentOf(int evaluated, int classes)
{
    return classes > 0 ? 100.0 * evaluated / classes : 0.0;
}

struct SearchRow {
    int start;
    const CandidateEvaluation* best;
    int evaluated;
};

std::vector<SearchRow> searchRows(const RunResult& run, const Index& index)
{
    std::vector<SearchRow> rows;
    for (const auto& t : run.searches) {
        const CandidateEvaluation* b = t.best ? index.at(*t.best) : nullptr;
        rows.push_back({t.start, b, t.evaluated});
    }
    std::stable_sort(rows.begin(), rows.end(), [](const SearchRow& a, const SearchRow& b) {
        if (!a.best || !b.best)
            return a.best != nullptr && b.best == nullptr;
        return search::betterCandidate(*a.best, *b.best);
    });
    return rows;
}

bool racedRun(const RunResult& run)
{
    const auto s = run.experiment.find("search");
    return s != run.experiment.end() && s->is_object() &&
           s->value("strategy", std::string()) == "racing";
}

// The order the tables list a run's candidates in, the order its answer is chosen by: a race's by
// the replicates' mean wKL (candidates the filter rejected last), any other run's as stored.
std::vector<const CandidateEvaluation*> rankedEvaluations(const RunResult& run)
{
    std::vector<const CandidateEvaluation*> out;
    for (const auto& e : run.evaluations)
        out.push_back(&e);
    if (racedRun(run))
        std::stable_sort(out.begin(), out.end(), [](const auto* a, const auto* b) {
            if (a->passedFilter != b->passedFilter)
                return a->passedFilter;
            return search::replicateSummary(*a).mean < search::replicateSummary(*b).mean;
        });
    return out;
}

bool replicateRule(const RunResult& run)
{
    return run.answer.plausible.rule == search::PlausibleRule::Replicates;
}

// "mean ± s.e. (n)" of a candidate's replicate wKLs, for tables under the replicate rule.
std::string replicateCell(const CandidateEvaluation& e, bool latex)
{
    const auto r = search::replicateSummary(e);
    if (!r.hasSpread())
        return "-";
    if (latex)
        return latexScientific(r.mean) + " $\\pm$ " + latexScientific(r.standardError, 1) + " (" +
               std::to_string(r.count) + ")";
    return scientific(r.mean) + " ± " + scientific(r.standardError, 1) + " (" +
           std::to_string(r.count) + ")";
}

// A candidate's scores in a short record: the wKL (null when not computed) and, for a run ranked
// by it, the optimality gap.
json withScores(json record, const CandidateEvaluation& e)
{
    record["wkl"] = std::isnan(e.wkl) ? json() : json(e.wkl);
    if (e.rankedByGap)
        record["gap"] = e.gap;
    return record;
}

json plausibleJson(const search::PlausibleSet& set)
{
    json members = json::array();
    for (const auto& m : set.members) {
        json j = withScores({{"spec", m.evaluation.spec}, {"canonical", m.evaluation.key.toHex()}},
                            m.evaluation);
        if (m.replicates.hasSpread()) {
            j["mean_wkl"] = m.replicates.mean;
            j["wkl_se"] = m.replicates.standardError;
            j["replicates"] = m.replicates.count;
        }
        if (std::isfinite(m.p))
            j["p"] = m.p;
        members.push_back(std::move(j));
    }
    json out = {{"rule", search::plausibleRuleName(set.rule)}, {"members", members}};
    if (set.rule == search::PlausibleRule::Replicates)
        out["alpha"] = search::kPlausibleAlpha;
    return out;
}

} // namespace

RunResult newRunResult(const std::string& command, const Experiment& experiment,
                       const std::optional<logic::Explanation>& targetSpec,
                       const std::string& targetDescription, const logic::ExplanationSpace& space,
                       int threads)
{
    RunResult run;
    run.command = command;
    run.experiment = toJson(experiment);
    if (!experiment.file.empty()) {
        std::error_code ec;
        const auto absolute = std::filesystem::absolute(experiment.file, ec);
        run.experimentFile = ec ? experiment.file.string() : absolute.lexically_normal().string();
    }
    run.predicateNames = experiment.predicates.names();
    run.spaceStrings = space.stringCount();
    run.spaceClasses = space.classCount();
    run.targetSpec = targetSpec;
    run.targetDescription = targetDescription;
    run.threads = threads;
    return run;
}

std::string strategySummary(const RunResult& run)
{
    if (run.command != "search")
        return run.command;
    // Runs stored before search.strategy existed were all the paper's search.
    std::string strategy = "paper";
    if (const auto search = run.experiment.find("search");
        search != run.experiment.end() && search->is_object())
        if (const auto it = search->find("strategy"); it != search->end() && it->is_string())
            strategy = it->get<std::string>();
    if (strategy != "auto")
        return strategy;
    if (static_cast<int>(run.evaluations.size()) >= run.spaceClasses)
        return "auto: every class";
    return "auto: " + std::to_string(run.searches.size()) + " starts";
}

search::Answer answerOfRead(const RunResult& run)
{
    double tolerance = 0.01;
    if (const auto e = run.experiment.find("evaluation");
        e != run.experiment.end() && e->is_object())
        tolerance = e->value("near_tie_tolerance", 0.01);
    return search::answerOf(run.evaluations, tolerance,
                            racedRun(run) ? search::AnswerScore::ReplicateMean
                                          : search::AnswerScore::Kept);
}

json toResultsJson(const RunResult& run)
{
    const Index index = indexOf(run);
    json out;
    out["ltlens_results"] = 1;
    out["command"] = run.command;
    out["experiment"] = run.experiment;
    if (!run.experimentFile.empty())
        out["experiment_file"] = run.experimentFile;
    out["predicates"] = run.predicateNames;
    out["space"] = {{"strings", run.spaceStrings}, {"classes", run.spaceClasses}};
    out["target"] = run.targetDescription;
    out["target_spec"] =
        run.targetSpec ? json(logic::canonicalString(*run.targetSpec, run.predicateNames)) : json();
    if (run.answer.best) {
        out["best"] = evaluationJson(*run.answer.best, run.predicateNames);
        out["best"]["is_target"] = isTarget(run, run.answer.best->key);
    } else {
        out["best"] = nullptr;
    }
    json ties = json::array();
    for (const auto& e : run.answer.nearTies)
        ties.push_back(withScores({{"spec", e.spec}, {"canonical", e.key.toHex()}}, e));
    out["near_ties"] = ties;
    json twins = json::array();
    for (const auto& e : run.answer.twins)
        twins.push_back(withScores({{"spec", e.spec}, {"canonical", e.key.toHex()}}, e));
    out["twins"] = twins;
    out["plausible"] = plausibleJson(run.answer.plausible);
    out["strategy"] = strategySummary(run);
    if (!run.raceRounds.empty()) {
        json rounds = json::array();
        for (const auto& r : run.raceRounds)
            rounds.push_back({{"steps", r.steps},
                              {"candidates", r.candidates},
                              {"survivors", r.survivors},
                              {"replicates", r.replicates}});
        json dropped = json::array();
        const auto orNull = [](double v) { return std::isnan(v) ? json() : json(v); };
        for (const auto& e : run.raceEliminated)
            dropped.push_back({{"spec", e.spec},
                               {"canonical", e.key.toHex()},
                               {"wkl", e.wkl},
                               {"trained_steps", e.trainedSteps},
                               {"replicate_wkl", e.replicateWkl},
                               {"target_satisfaction", orNull(e.targetSatisfaction)},
                               {"uniform_satisfaction", orNull(e.uniformSatisfaction)}});
        out["race"] = {{"rounds", rounds}, {"eliminated", dropped}};
    }
    out["every_class_evaluated"] = static_cast<int>(run.evaluations.size()) >= run.spaceClasses;
    if (!run.searches.empty()) {
        const auto stats = search::startStatistics(run.searches, run.answer, run.evaluations);
        out["start_statistics"] = {{"starts", stats.starts},
                                   {"at_answer", stats.atAnswer},
                                   {"end_points", stats.endPoints},
                                   {"singletons", stats.singletons},
                                   {"miss_estimate", stats.missEstimate}};
    }
    const EvaluationLookup lookup =
        [&](const logic::CanonicalKey& k) -> const CandidateEvaluation* {
        const auto it = index.find(k);
        return it == index.end() ? nullptr : it->second;
    };
    const std::optional<logic::CanonicalKey> target =
        run.targetSpec ? std::optional(logic::canonicalKey(*run.targetSpec)) : std::nullopt;
    json searches = json::array();
    for (const auto& t : run.searches)
        searches.push_back(traceJson(t, lookup, run.predicateNames, run.spaceClasses, target));
    out["searches"] = searches;
    json evals = json::array();
    for (const auto& e : run.evaluations)
        evals.push_back(evaluationJson(e, run.predicateNames));
    out["evaluations"] = evals;
    if (run.landscape)
        out["landscape"] = landscapeJson(*run.landscape);
    out["timing"] = {{"wall_seconds", run.wallSeconds}, {"threads", run.threads}};
    return out;
}

namespace {

std::string replicateColumns(const CandidateEvaluation& e)
{
    const auto r = search::replicateSummary(e);
    if (!r.hasSpread())
        return "1,,";
    return std::to_string(r.count) + ',' + csvNumber(r.mean) + ',' + csvNumber(r.standardError);
}

} // namespace

std::string evaluationsCsv(const RunResult& run)
{
    std::ostringstream out;
    out << "rank,spec,canonical,wkl,utility,return,goal_probability,trap_probability,mean_length,"
           "entropy,"
           "passed_filter,evaluated_states,sweeps,seconds,is_target,target_satisfaction,"
           "uniform_satisfaction,fidelity_episodes,replicates,mean_wkl,wkl_se,plausible";
    // Columns of the optimality gap only where the run is ranked by it, so that the paper's
    // files keep their layout.
    const bool byGap = rankedByGap(run);
    out << (byGap ? ",gap,gap_temperature\n" : "\n");
    int rank = 0;
    for (const auto* ranked : rankedEvaluations(run)) {
        const auto& e = *ranked;
        out << ++rank << ',' << csvField(e.spec) << ',' << e.key.toHex() << ','
            << csvOptional(e.wkl) << ',' << csvNumber(e.utility) << ','
            << csvNumber(e.expectedReturn) << ',' << csvNumber(e.goalProbability) << ','
            << csvNumber(e.trapProbability) << ',' << csvNumber(e.meanLength) << ','
            << csvNumber(e.entropy) << ',' << (e.passedFilter ? "true" : "false") << ','
            << e.evaluatedStates << ',' << e.sweeps << ',' << csvNumber(e.seconds) << ','
            << (isTarget(run, e.key) ? "true" : "false") << ',' << csvOptional(e.targetSatisfaction)
            << ',' << csvOptional(e.uniformSatisfaction) << ',' << e.fidelityEpisodes << ','
            << replicateColumns(e) << ','
            << (run.answer.plausible.contains(e.key) ? "true" : "false");
        if (byGap)
            out << ',' << csvOptional(e.gap) << ',' << csvOptional(e.gapTemperature);
        out << '\n';
    }
    return out.str();
}

std::string searchesCsv(const RunResult& run)
{
    const Index index = indexOf(run);
    std::ostringstream out;
    const bool byGap = rankedByGap(run);
    out << "search,start_spec,best,wkl,evaluated,evaluated_percent,iterations,is_target"
        << (byGap ? ",gap\n" : "\n");
    for (const auto& t : run.searches) {
        const CandidateEvaluation* b = t.best ? index.at(*t.best) : nullptr;
        out << t.start + 1 << ',' << csvField(logic::toReference(t.startNode, run.predicateNames))
            << ',' << csvField(b ? b->spec : "") << ',' << (b ? csvOptional(b->wkl) : "") << ','
            << t.evaluated << ',' << csvNumber(percentOf(t.evaluated, run.spaceClasses)) << ','
            << t.iterations << ',' << (b && isTarget(run, b->key) ? "true" : "false");
        if (byGap)
            out << ',' << (b ? csvOptional(b->gap) : "");
        out << '\n';
    }
    return out.str();
}

std::string tableMarkdown(const RunResult& run, int topRows)
{
    const Index index = indexOf(run);
    std::ostringstream out;
    if (!run.searches.empty()) {
        const bool extra = replicateRule(run);
        out << "| Search | Explanation | " << scoreHeading(run, false) << " | Searched specs [%] |"
            << (extra ? " Mean wKL ± s.e. (replicates) | Plausible |" : "")
            << "\n|---:|---|---:|---:|" << (extra ? "---:|---|" : "") << "\n";
        int n = 0;
        for (const auto& row : searchRows(run, index)) {
            ++n;
            if (!row.best) {
                out << "| " << n << " | (no candidate passed the filter) | - | "
                    << csvNumber(std::round(percentOf(row.evaluated, run.spaceClasses) * 100) / 100)
                    << " |" << (extra ? " - | - |" : "") << "\n";
                continue;
            }
            const bool bold = isTarget(run, row.best->key);
            const std::string b = bold ? "**" : "";
            char pct[32];
            std::snprintf(pct, sizeof pct, "%.2f", percentOf(row.evaluated, run.spaceClasses));
            out << "| " << b << n << b << " | " << b
                << logic::toUnicode(row.best->canonical, run.predicateNames) << b << " | " << b
                << scientific(row.best->rankedScore()) << b << " | " << b << pct << b << " |";
            if (extra)
                out << ' ' << replicateCell(*row.best, false) << " | "
                    << (run.answer.plausible.contains(row.best->key) ? "yes" : "no") << " |";
            out << "\n";
        }
        return out.str();
    }
    const bool extra = replicateRule(run);
    out << "| Rank | Explanation | " << scoreHeading(run, false) << " | Return | Filter |"
        << (extra ? " Mean wKL ± s.e. (replicates) | Plausible |" : "")
        << "\n|---:|---|---:|---:|---|" << (extra ? "---:|---|" : "") << "\n";
    int rank = 0;
    for (const auto* ranked : rankedEvaluations(run)) {
        const auto& e = *ranked;
        if (++rank > topRows)
            break;
        const std::string b = isTarget(run, e.key) ? "**" : "";
        char ret[32];
        std::snprintf(ret, sizeof ret, "%.4f", e.expectedReturn);
        out << "| " << b << rank << b << " | " << b
            << logic::toUnicode(e.canonical, run.predicateNames) << b << " | " << b
            << scientific(e.rankedScore()) << b << " | " << ret << " | "
            << (e.passedFilter ? "passed" : "filtered out") << " |";
        if (extra)
            out << ' ' << replicateCell(e, false) << " | "
                << (run.answer.plausible.contains(e.key) ? "yes" : "no") << " |";
        out << "\n";
    }
    return out.str();
}

std::string tableLatex(const RunResult& run, int topRows)
{
    const Index index = indexOf(run);
    std::ostringstream out;
    auto bold = [](bool on, const std::string& s, bool math) {
        if (!on)
            return s;
        return math ? "\\pmb{" + s + "}" : "\\textbf{" + s + "}";
    };
    if (!run.searches.empty()) {
        const bool extra = replicateRule(run);
        out << "% ltlens: one row per search, sorted by wKL; the target's rows in bold\n"
            << (extra ? "\\begin{tabular}{c|lcccc}\n" : "\\begin{tabular}{c|lcc}\n")
            << "Search & Explanations & " << scoreHeading(run, true)
            << " & \\begin{tabular}{c} Searched\\\\ specs "
               "[\\%] \\end{tabular}"
            << (extra ? " & Mean $\\pm$ s.e. (replicates) & Plausible" : "") << " \\\\\n"
            << "\\hline\n";
        int n = 0;
        for (const auto& row : searchRows(run, index)) {
            ++n;
            if (!row.best) {
                out << n << " & - & - & -" << (extra ? " & - & -" : "") << " \\\\\n";
                continue;
            }
            const bool t = isTarget(run, row.best->key);
            char pct[32];
            std::snprintf(pct, sizeof pct, "%.2f", percentOf(row.evaluated, run.spaceClasses));
            const std::string wkl = latexScientific(row.best->rankedScore());
            out << bold(t, std::to_string(n), false) << " & $"
                << bold(t, logic::toLatex(row.best->canonical, run.predicateNames), true) << "$ & "
                << (t ? "$\\mathbf{" + wkl.substr(1, wkl.size() - 2) + "}$" : wkl) << " & "
                << bold(t, pct, false);
            if (extra)
                out << " & " << replicateCell(*row.best, true) << " & "
                    << (run.answer.plausible.contains(row.best->key) ? "yes" : "no");
            out << " \\\\\n";
        }
        out << "\\end{tabular}\n";
        return out.str();
    }
    const bool extra = replicateRule(run);
    out << "% ltlens: exhaustive evaluation, best first; the target's row in bold\n"
        << (extra ? "\\begin{tabular}{c|lcccc}\n" : "\\begin{tabular}{c|lcc}\n")
        << "Rank & Explanations & " << scoreHeading(run, true) << " & Return"
        << (extra ? " & Mean $\\pm$ s.e. (replicates) & Plausible" : "") << " \\\\\n\\hline\n";
    int rank = 0;
    for (const auto* ranked : rankedEvaluations(run)) {
        const auto& e = *ranked;
        if (++rank > topRows)
            break;
        const bool t = isTarget(run, e.key);
        char ret[32];
        std::snprintf(ret, sizeof ret, "%.4f", e.expectedReturn);
        const std::string wkl = latexScientific(e.rankedScore());
        out << bold(t, std::to_string(rank), false) << " & $"
            << bold(t, logic::toLatex(e.canonical, run.predicateNames), true) << "$ & "
            << (t ? "$\\mathbf{" + wkl.substr(1, wkl.size() - 2) + "}$" : wkl) << " & " << ret;
        if (extra)
            out << " & " << replicateCell(e, true) << " & "
                << (run.answer.plausible.contains(e.key) ? "yes" : "no");
        out << " \\\\\n";
    }
    out << "\\end{tabular}\n";
    return out.str();
}

void writeRunFiles(const RunResult& run, const std::filesystem::path& dir)
{
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
        throw InputError(dir.string() + ": cannot create the output folder (" + ec.message() + ")");
    // All five are written before any replaces its old version, so a failure leaves the previous
    // set whole.
    AtomicFiles files;
    files.stage(dir / "results.json", toResultsJson(run).dump(2) + "\n");
    files.stage(dir / "evaluations.csv", evaluationsCsv(run));
    files.stage(dir / "searches.csv", searchesCsv(run));
    files.stage(dir / "table.md", tableMarkdown(run));
    files.stage(dir / "table.tex", tableLatex(run));
    files.commit();
}

} // namespace ltlens::store
