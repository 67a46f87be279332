#include "run_json.h"

#include "logic/parser.h"
#include "logic/printers.h"
#include "search/replicate_statistics.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ltlens::store {

using nlohmann::json;
using search::CandidateEvaluation;

namespace {

template <typename T>
T field(const json& j, const char* name, const std::string& where)
{
    if (!j.is_object() || !j.contains(name))
        throw InputError(where + "." + name + ": missing");
    try {
        return j.at(name).get<T>();
    } catch (const json::exception&) {
        throw InputError(where + "." + name + ": wrong type");
    }
}

logic::Explanation parseSpec(const std::string& spec, const std::vector<std::string>& names,
                             const std::string& where)
{
    try {
        return logic::parseExplanation(spec, logic::PredicateSet::fromNames(names));
    } catch (const logic::ParseError& e) {
        throw InputError(where + ": " + e.what());
    }
}

double percentOf(int evaluated, int classes)
{
    return classes > 0 ? 100.0 * evaluated / classes : 0.0;
}

// Fidelity figures that were not computed are NaN in memory and null in files.
json numberOrNull(double v)
{
    return std::isnan(v) ? json() : json(v);
}

double numberOrNan(const json& e, const char* key)
{
    const auto it = e.find(key);
    return it != e.end() && it->is_number() ? it->get<double>()
                                            : std::numeric_limits<double>::quiet_NaN();
}

// A figure that may be null (not measured, NaN in memory) or absent (files from before it,
// `absent`); InputError when it is neither a number nor null.
double measuredOrNan(const json& e, const char* key, double absent, const std::string& where)
{
    const auto it = e.find(key);
    if (it == e.end())
        return absent;
    if (it->is_null())
        return std::numeric_limits<double>::quiet_NaN();
    return field<double>(e, key, where);
}

} // namespace

json evaluationJson(const CandidateEvaluation& e, const std::vector<std::string>& names)
{
    json out = {{"spec", e.spec},
                {"canonical", e.key.toHex()},
                {"unicode", logic::toUnicode(e.canonical, names)},
                {"wkl", numberOrNull(e.wkl)},
                {"utility", e.utility},
                {"return", numberOrNull(e.expectedReturn)},
                {"goal_probability", numberOrNull(e.goalProbability)},
                {"trap_probability", numberOrNull(e.trapProbability)},
                {"mean_length", numberOrNull(e.meanLength)},
                {"entropy", e.entropy},
                {"passed_filter", e.passedFilter},
                {"target_satisfaction", numberOrNull(e.targetSatisfaction)},
                {"uniform_satisfaction", numberOrNull(e.uniformSatisfaction)},
                {"evaluated_states", e.evaluatedStates},
                {"sweeps", e.sweeps},
                {"converged", e.converged},
                {"learner", e.learner},
                {"temperature", e.temperature},
                {"seconds", e.seconds},
                {"solve_seconds", e.solveSeconds},
                {"return_seconds", e.returnSeconds},
                {"kl_seconds", e.klSeconds}};
    if (e.trainedSteps > 0)
        out["trained_steps"] = e.trainedSteps;
    // Written only under the optimality gap, so that wKL records keep their shape.
    if (e.rankedByGap || !std::isnan(e.gap)) {
        out["score"] = e.rankedByGap ? "optimality-gap" : "wkl";
        out["gap"] = numberOrNull(e.gap);
        out["gap_temperature"] = numberOrNull(e.gapTemperature);
    }
    // Written only for Monte Carlo figures, so that exact records keep their shape.
    if (e.fidelityEpisodes > 0)
        out["fidelity_episodes"] = e.fidelityEpisodes;
    addReplicates(out, e);
    return out;
}

void addReplicates(json& out, const CandidateEvaluation& e)
{
    // Written only with several replicates, so that one-replicate records keep their shape.
    if (e.replicateWkl.empty())
        return;
    out["replicate_wkl"] = e.replicateWkl;
    out["replicate_entropy"] = e.replicateEntropy;
    out["kept_replicate"] = e.keptReplicate;
    // Derived, for readers of results.json; recomputed from replicate_wkl when read back.
    const auto summary = search::replicateSummary(e);
    out["mean_wkl"] = summary.mean;
    out["wkl_se"] = summary.standardError;
}

CandidateEvaluation evaluationFromJson(const json& e, const std::vector<std::string>& names,
                                       const std::string& where)
{
    CandidateEvaluation c;
    c.canonical = logic::canonicalize(
        parseSpec(field<std::string>(e, "spec", where), names, where + ".spec"));
    c.key = logic::canonicalKey(c.canonical);
    c.spec = logic::toReference(c.canonical, names);
    // null: not computed (a run ranked by the optimality gap trains nothing).
    c.wkl = e.contains("wkl") && e.at("wkl").is_null() ? std::numeric_limits<double>::quiet_NaN()
                                                       : field<double>(e, "wkl", where);
    if (e.contains("score")) {
        const auto score = field<std::string>(e, "score", where);
        if (score != "wkl" && score != "optimality-gap")
            throw InputError(where + ".score: unknown score '" + score +
                             "' (known: wkl, optimality-gap)");
        c.rankedByGap = score == "optimality-gap";
        c.gap = numberOrNan(e, "gap");
        c.gapTemperature = numberOrNan(e, "gap_temperature");
        if (c.rankedByGap && std::isnan(c.gap))
            throw InputError(where + ".gap: expected a number for a run ranked by the gap");
    }
    c.utility = field<double>(e, "utility", where);
    // null: not measured (a race's judgements below the full budget roll nothing out).
    c.expectedReturn = e.contains("return") && e.at("return").is_null()
                           ? std::numeric_limits<double>::quiet_NaN()
                           : field<double>(e, "return", where);
    c.goalProbability = measuredOrNan(e, "goal_probability", 0.0, where);
    c.trapProbability = measuredOrNan(e, "trap_probability", 0.0, where);
    c.meanLength = measuredOrNan(e, "mean_length", 0.0, where);
    c.passedFilter = field<bool>(e, "passed_filter", where);
    c.targetSatisfaction = numberOrNan(e, "target_satisfaction");
    c.uniformSatisfaction = numberOrNan(e, "uniform_satisfaction");
    if (e.contains("trained_steps"))
        c.trainedSteps = std::max<std::int64_t>(0, field<std::int64_t>(e, "trained_steps", where));
    if (e.contains("fidelity_episodes"))
        c.fidelityEpisodes = std::max(0, field<int>(e, "fidelity_episodes", where));
    c.entropy = e.value("entropy", 0.0);
    c.evaluatedStates = e.value("evaluated_states", 0);
    c.sweeps = e.value("sweeps", 0);
    c.converged = e.value("converged", true);
    c.learner = e.value("learner", std::string());
    c.temperature = e.value("temperature", 0.0);
    c.seconds = e.value("seconds", 0.0);
    c.solveSeconds = e.value("solve_seconds", 0.0);
    c.returnSeconds = e.value("return_seconds", 0.0);
    c.klSeconds = e.value("kl_seconds", 0.0);
    if (e.contains("replicate_wkl")) {
        c.replicateWkl = field<std::vector<double>>(e, "replicate_wkl", where);
        c.replicateEntropy = field<std::vector<double>>(e, "replicate_entropy", where);
        c.keptReplicate = field<int>(e, "kept_replicate", where);
    }
    if (c.replicateEntropy.size() != c.replicateWkl.size() || c.keptReplicate < 0 ||
        (!c.replicateWkl.empty() && c.keptReplicate >= static_cast<int>(c.replicateWkl.size())))
        throw InputError(where + ": replicate_wkl, replicate_entropy and kept_replicate disagree");
    return c;
}

json traceJson(const search::SearchTrace& t, const EvaluationLookup& lookup,
               const std::vector<std::string>& names, int spaceClasses,
               const std::optional<logic::CanonicalKey>& target)
{
    auto known = [&](const logic::CanonicalKey& k) {
        const CandidateEvaluation* e = lookup(k);
        if (!e)
            throw std::logic_error("search trace: candidate " + k.toHex() + " has no evaluation");
        return e;
    };
    json s;
    s["start"] = t.start + 1;
    s["start_spec"] = logic::toReference(t.startNode, names);
    if (t.final.predicateCount() > 0) // a start still running has not stopped anywhere yet
        s["final"] = logic::canonicalString(t.final, names);
    if (t.best) {
        const auto* b = known(*t.best);
        s["best"] = b->spec;
        s["canonical"] = b->key.toHex();
        s["utility"] = b->utility;
        s["wkl"] = numberOrNull(b->wkl);
        if (b->rankedByGap)
            s["gap"] = b->gap;
        s["is_target"] = target && *target == b->key;
    } else {
        s["best"] = nullptr;
    }
    s["evaluated"] = t.evaluated;
    s["evaluated_percent"] = percentOf(t.evaluated, spaceClasses);
    s["iterations"] = t.iterations;
    json path = json::array();
    for (const auto& p : t.path)
        path.push_back(logic::toReference(p, names));
    s["path"] = path;
    json steps = json::array();
    for (const auto& step : t.steps) {
        json st;
        st["iteration"] = step.iteration;
        st["node"] = logic::toReference(step.node, names);
        st["kind"] = search::toString(step.kind);
        json cands = json::array();
        for (const auto& k : step.candidates) {
            const auto* c = known(k);
            json cand = {{"spec", c->spec},
                         {"wkl", numberOrNull(c->wkl)},
                         {"return", c->expectedReturn},
                         {"passed_filter", c->passedFilter}};
            if (c->rankedByGap)
                cand["gap"] = c->gap;
            cands.push_back(std::move(cand));
        }
        st["candidates"] = cands;
        steps.push_back(st);
    }
    s["steps"] = steps;
    return s;
}

search::SearchTrace traceFromJson(const json& s, const std::vector<std::string>& names,
                                  const std::string& where)
{
    search::SearchTrace t;
    t.start = field<int>(s, "start", where) - 1;
    const std::string startSpec = field<std::string>(s, "start_spec", where);
    t.startNode = parseSpec(startSpec, names, where + ".start_spec");
    // Stores written before 2026-12-15 gave a running start the final "F() & G()".
    if (s.contains("final") && s.at("final") != "F() & G()")
        t.final = parseSpec(field<std::string>(s, "final", where), names, where + ".final");
    if (s.contains("best") && s.at("best").is_string()) {
        t.best =
            logic::canonicalKey(parseSpec(s.at("best").get<std::string>(), names, where + ".best"));
        t.bestUtility = s.value("utility", 0.0);
    }
    t.evaluated = s.value("evaluated", 0);
    t.iterations = s.value("iterations", 0);
    for (const auto& p : s.value("path", json::array()))
        t.path.push_back(parseSpec(p.get<std::string>(), names, where + ".path"));
    const json steps = s.value("steps", json::array());
    for (size_t k = 0; k < steps.size(); ++k) {
        const json& st = steps[k];
        const std::string at = where + ".steps[" + std::to_string(k) + "]";
        search::StepRecord r;
        r.iteration = st.value("iteration", 0);
        r.node = parseSpec(field<std::string>(st, "node", at), names, at + ".node");
        const std::string kind = st.value("kind", std::string("neighbourhood"));
        r.kind = kind == "expansion"   ? search::StepKind::Expansion
                 : kind == "extension" ? search::StepKind::Extension
                                       : search::StepKind::Neighbourhood;
        for (const auto& c : st.value("candidates", json::array()))
            r.candidates.push_back(logic::canonicalKey(
                parseSpec(field<std::string>(c, "spec", at), names, at + ".candidates")));
        t.steps.push_back(std::move(r));
    }
    return t;
}

json landscapeJson(const search::Landscape& l)
{
    json optima = json::array();
    for (const auto& o : l.optima)
        optima.push_back(
            {{"spec", o.spec},
             {"canonical", o.key.toHex()},
             {"wkl", o.wkl},
             {"vector_starts", o.vectorStarts},
             {"class_starts", o.classStarts},
             {"probability", l.vectorStarts ? double(o.vectorStarts) / l.vectorStarts : 0.0}});
    return {{"vector_starts", l.vectorStarts},
            {"class_starts", l.classStarts},
            {"success_probability_vectors", l.successVectors},
            {"success_probability_classes", l.successClasses},
            {"mean_evaluated_per_start", l.meanEvaluated},
            {"optima", optima}};
}

search::Landscape landscapeFromJson(const json& j, const std::vector<std::string>& names,
                                    const std::string& where)
{
    search::Landscape l;
    l.vectorStarts = field<int>(j, "vector_starts", where);
    l.classStarts = field<int>(j, "class_starts", where);
    l.successVectors = field<double>(j, "success_probability_vectors", where);
    l.successClasses = field<double>(j, "success_probability_classes", where);
    l.meanEvaluated = j.value("mean_evaluated_per_start", 0.0);
    const json optima = j.value("optima", json::array());
    for (size_t k = 0; k < optima.size(); ++k) {
        const std::string at = where + ".optima[" + std::to_string(k) + "]";
        search::LandscapeOptimum o;
        o.spec = field<std::string>(optima[k], "spec", at);
        o.key = logic::canonicalKey(parseSpec(o.spec, names, at + ".spec"));
        o.wkl = field<double>(optima[k], "wkl", at);
        o.vectorStarts = field<int>(optima[k], "vector_starts", at);
        o.classStarts = field<int>(optima[k], "class_starts", at);
        l.optima.push_back(std::move(o));
    }
    return l;
}

} // namespace ltlens::store
