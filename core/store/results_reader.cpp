#include "results_reader.h"

#include "logic/parser.h"
#include "logic/printers.h"
#include "util/errors.h"

#include <fstream>
#include <sstream>

namespace ltlens::store {

using nlohmann::json;

namespace {

json readJson(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw InputError(file.string() + ": cannot open the file");
    std::ostringstream text;
    text << in.rdbuf();
    try {
        return json::parse(text.str());
    } catch (const json::parse_error& e) {
        throw InputError(file.string() + ": invalid JSON (" + std::string(e.what()) + ")");
    }
}

template <typename T>
T field(const json& j, const char* name, const std::string& where)
{
    if (!j.contains(name))
        throw InputError(where + "." + name + ": missing");
    try {
        return j.at(name).get<T>();
    } catch (const json::exception&) {
        throw InputError(where + "." + name + ": wrong type");
    }
}

} // namespace

bool isResultsFile(const std::filesystem::path& file)
{
    try {
        const json j = readJson(file);
        return j.is_object() && j.contains("ltlens_results");
    } catch (const InputError&) {
        return false;
    }
}

RunResult readResultsJson(const std::filesystem::path& path)
{
    const json j = readJson(path);
    const std::string file = path.string();
    if (!j.is_object() || !j.contains("ltlens_results"))
        throw InputError(file + ": not an ltlens results file (no 'ltlens_results' field)");
    RunResult run;
    run.command = field<std::string>(j, "command", file);
    run.experiment = j.value("experiment", json::object());
    run.predicateNames = field<std::vector<std::string>>(j, "predicates", file);
    const logic::PredicateSet predicates = logic::PredicateSet::fromNames(run.predicateNames);
    const json& space = j.at("space");
    run.spaceStrings = field<std::int64_t>(space, "strings", file + ": space");
    run.spaceClasses = field<int>(space, "classes", file + ": space");
    run.targetDescription = j.value("target", std::string());
    auto parse = [&](const std::string& spec, const std::string& where) {
        try {
            return logic::parseExplanation(spec, predicates);
        } catch (const logic::ParseError& e) {
            throw InputError(file + ": " + where + ": " + e.what());
        }
    };
    if (j.contains("target_spec") && j.at("target_spec").is_string())
        run.targetSpec = parse(j.at("target_spec").get<std::string>(), "target_spec");
    const json& evals = j.at("evaluations");
    for (size_t k = 0; k < evals.size(); ++k) {
        const std::string where = file + ": evaluations[" + std::to_string(k) + "]";
        const json& e = evals[k];
        search::CandidateEvaluation c;
        c.canonical = logic::canonicalize(
            parse(field<std::string>(e, "spec", where), "evaluations[" + std::to_string(k) + "]"));
        c.key = logic::canonicalKey(c.canonical);
        c.spec = logic::toReference(c.canonical, run.predicateNames);
        c.wkl = field<double>(e, "wkl", where);
        c.utility = field<double>(e, "utility", where);
        c.expectedReturn = field<double>(e, "return", where);
        c.goalProbability = e.value("goal_probability", 0.0);
        c.trapProbability = e.value("trap_probability", 0.0);
        c.meanLength = e.value("mean_length", 0.0);
        c.entropy = e.value("entropy", 0.0);
        c.passedFilter = field<bool>(e, "passed_filter", where);
        c.evaluatedStates = e.value("evaluated_states", 0);
        c.sweeps = e.value("sweeps", 0);
        c.converged = e.value("converged", true);
        c.learner = e.value("learner", std::string());
        c.temperature = e.value("temperature", 0.0);
        c.seconds = e.value("seconds", 0.0);
        run.evaluations.push_back(std::move(c));
    }
    if (j.contains("searches")) {
        const json& searches = j.at("searches");
        for (size_t k = 0; k < searches.size(); ++k) {
            const json& s = searches[k];
            const std::string where = "searches[" + std::to_string(k) + "]";
            search::SearchTrace t;
            t.start = field<int>(s, "start", file + ": " + where) - 1;
            t.startNode = parse(field<std::string>(s, "start_spec", file + ": " + where),
                                where + ".start_spec");
            t.final = parse(s.value("final", field<std::string>(s, "start_spec", where)),
                            where + ".final");
            if (s.contains("best") && s.at("best").is_string()) {
                t.best =
                    logic::canonicalKey(parse(s.at("best").get<std::string>(), where + ".best"));
                t.bestUtility = s.value("utility", 0.0);
            }
            t.evaluated = s.value("evaluated", 0);
            t.iterations = s.value("iterations", 0);
            for (const auto& p : s.value("path", json::array()))
                t.path.push_back(parse(p.get<std::string>(), where + ".path"));
            for (const auto& st : s.value("steps", json::array())) {
                search::StepRecord r;
                r.iteration = st.value("iteration", 0);
                r.node = parse(st.at("node").get<std::string>(), where + ".steps.node");
                const std::string kind = st.value("kind", std::string("neighbourhood"));
                r.kind = kind == "expansion"
                             ? search::StepKind::Expansion
                             : (kind == "extension" ? search::StepKind::Extension
                                                    : search::StepKind::Neighbourhood);
                for (const auto& c : st.value("candidates", json::array()))
                    r.candidates.push_back(logic::canonicalKey(
                        parse(c.at("spec").get<std::string>(), where + ".steps")));
                t.steps.push_back(std::move(r));
            }
            run.searches.push_back(std::move(t));
        }
    }
    const double tolerance = run.experiment.contains("evaluation")
                                 ? run.experiment["evaluation"].value("near_tie_tolerance", 0.01)
                                 : 0.01;
    run.answer = search::answerOf(run.evaluations, tolerance);
    if (j.contains("timing")) {
        run.wallSeconds = j["timing"].value("wall_seconds", 0.0);
        run.threads = j["timing"].value("threads", 1);
    }
    return run;
}

} // namespace ltlens::store
