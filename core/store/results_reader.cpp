#include "results_reader.h"

#include "logic/parser.h"
#include "logic/printers.h"
#include "run_json.h"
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
    } catch (const json::exception& e) {
        // parse_error, and out_of_range for a number beyond double's range.
        throw InputError(file.string() + ": invalid JSON (" + std::string(e.what()) + ")");
    }
}

template <typename T>
T field(const json& j, const char* name, const std::string& where)
{
    // `where` is "file: a.b" (fields are joined with a dot) or just "file:".
    const std::string at = where.back() == ':' ? where + " " + name : where + "." + name;
    if (!j.is_object() || !j.contains(name))
        throw InputError(at + ": missing");
    try {
        return j.at(name).get<T>();
    } catch (const json::exception&) {
        throw InputError(at + ": wrong type");
    }
}

} // namespace

bool isResultsFile(const std::filesystem::path& file)
{
    try {
        const json j = readJson(file);
        return j.is_object() && j.contains("ltlens_results");
    } catch (const std::exception&) {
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
    run.command = field<std::string>(j, "command", file + ":");
    run.experiment = j.value("experiment", json::object());
    if (j.contains("experiment_file"))
        run.experimentFile = field<std::string>(j, "experiment_file", file + ":");
    run.predicateNames = field<std::vector<std::string>>(j, "predicates", file + ":");
    const logic::PredicateSet predicates = logic::PredicateSet::fromNames(run.predicateNames);
    if (!j.contains("space") || !j.at("space").is_object())
        throw InputError(file + ": space: missing");
    const json& space = j.at("space");
    run.spaceStrings = field<std::int64_t>(space, "strings", file + ": space");
    run.spaceClasses = field<int>(space, "classes", file + ": space");
    run.targetDescription = j.value("target", std::string());
    if (j.contains("target_spec") && j.at("target_spec").is_string()) {
        try {
            run.targetSpec =
                logic::parseExplanation(j.at("target_spec").get<std::string>(), predicates);
        } catch (const logic::ParseError& e) {
            throw InputError(file + ": target_spec: " + e.what());
        }
    }
    if (!j.contains("evaluations") || !j.at("evaluations").is_array())
        throw InputError(file + ": evaluations: missing or not a list");
    const json& evals = j.at("evaluations");
    for (size_t k = 0; k < evals.size(); ++k)
        run.evaluations.push_back(evaluationFromJson(
            evals[k], run.predicateNames, file + ": evaluations[" + std::to_string(k) + "]"));
    const json searches = j.value("searches", json::array());
    for (size_t k = 0; k < searches.size(); ++k)
        run.searches.push_back(traceFromJson(searches[k], run.predicateNames,
                                             file + ": searches[" + std::to_string(k) + "]"));
    run.answer = answerOfRead(run);
    if (j.contains("landscape") && j.at("landscape").is_object()) {
        run.landscape =
            landscapeFromJson(j.at("landscape"), run.predicateNames, file + ": landscape");
        run.landscape->best = run.answer.best;
    }
    if (j.contains("timing")) {
        run.wallSeconds = j["timing"].value("wall_seconds", 0.0);
        run.threads = j["timing"].value("threads", 1);
    }
    return run;
}

} // namespace ltlens::store
