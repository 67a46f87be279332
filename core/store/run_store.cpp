#include "run_store.h"

#include "env/registry.h"
#include "logic/parser.h"
#include "logic/predicate.h"
#include "logic/printers.h"
#include "run_json.h"
#include "search/search_runner.h"
#include "store_sql.h"
#include "util/sha256.h"

#include <cstring>
#include <fstream>
#include <limits>

#include <unistd.h>

namespace ltlens::store {

using nlohmann::json;
using search::CandidateEvaluation;
using namespace sql;

namespace {

// Bumped when a change to the evaluator alters the numbers of an evaluation, so that a store
// written by an older build is not re-used for them.
constexpr int kMethodVersion = 1;

template <typename T>
std::string floatsBlob(const std::vector<T>& v)
{
    return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

RunStatus statusFromString(const std::string& s)
{
    if (s == "finished")
        return RunStatus::Finished;
    if (s == "stopped")
        return RunStatus::Stopped;
    if (s == "failed")
        return RunStatus::Failed;
    return RunStatus::Running;
}

// Every read of stored JSON goes through here: whatever is wrong with it (not JSON, a field of
// the wrong type, a formula that does not parse) becomes one StoreError line naming `where`.
template <typename F>
auto fromStored(const std::string& where, F&& read, const std::string& damaged = "damaged data")
{
    try {
        return read();
    } catch (const StoreError&) {
        throw;
    } catch (const json::parse_error&) {
        throw StoreError(where + ": " + damaged + " (not JSON)");
    } catch (const json::exception& e) {
        throw StoreError(where + ": " + damaged + " (" + e.what() + ")");
    } catch (const InputError& e) {
        throw StoreError(e.what());
    }
}

CandidateEvaluation storedEvaluation(const std::string& file, std::int64_t id,
                                     const std::string& text, const std::vector<std::string>& names,
                                     std::vector<float> residuals, std::vector<float> steps,
                                     std::vector<float> returns)
{
    const std::string where = file + ": evaluation " + std::to_string(id);
    CandidateEvaluation e = fromStored(
        where, [&] { return evaluationFromJson(json::parse(text), names, where + ": data"); });
    e.residuals = std::move(residuals);
    e.curveSteps = std::move(steps);
    e.curveReturns = std::move(returns);
    return e;
}

// The stored experiment's fields that a stored run's readers use, checked with a message each.
void checkStoredExperiment(const json& x, const std::string& where)
{
    auto wrong = [&](const std::string& field, const char* expected) {
        throw StoreError(where + ": the stored experiment is damaged (" + field + ": expected " +
                         expected + ")");
    };
    if (!x.is_object())
        wrong("the experiment", "an object");
    if (x.contains("name") && !x["name"].is_string())
        wrong("name", "a string");
    if (!x.contains("predicates") || !x["predicates"].is_array())
        wrong("predicates", "an array");
    for (size_t k = 0; k < x["predicates"].size(); ++k) {
        const json& p = x["predicates"][k];
        if (!p.is_object() || !p.contains("name") || !p["name"].is_string())
            wrong("predicates[" + std::to_string(k) + "].name", "a string");
    }
    if (x.contains("evaluation")) {
        if (!x["evaluation"].is_object())
            wrong("evaluation", "an object");
        if (x["evaluation"].contains("near_tie_tolerance") &&
            !x["evaluation"]["near_tie_tolerance"].is_number())
            wrong("evaluation.near_tie_tolerance", "a number");
    }
    if (x.contains("search")) {
        if (!x["search"].is_object())
            wrong("search", "an object");
        for (const char* flag : {"clauses", "unused_predicates"})
            if (x["search"].contains(flag) && !x["search"][flag].is_boolean())
                wrong(std::string("search.") + flag, "true or false");
    }
}

} // namespace

const char* toString(RunStatus status)
{
    switch (status) {
    case RunStatus::Running:
        return "running";
    case RunStatus::Finished:
        return "finished";
    case RunStatus::Stopped:
        return "stopped";
    case RunStatus::Failed:
        return "failed";
    case RunStatus::Interrupted:
        return "interrupted";
    }
    return "?";
}

EvaluationContext evaluationContext(const Experiment& experiment,
                                    const std::optional<std::filesystem::path>& policyOverride)
{
    const json full = toJson(experiment);
    json environment = full.at("environment");
    // A file setting (capture-the-flag's map) is keyed by its content.
    if (const auto* builtin = experiment.environment.builtin) {
        const json settings = json::parse(experiment.environment.settingsJson);
        json& where = builtin->inlineSettings.empty() ? environment["settings"] : environment;
        for (const auto& name : builtin->fileSettings)
            if (settings.contains(name) && settings.at(name).is_string())
                where[name] = sha256OfFile(settings.at(name).get<std::string>());
        if (where.is_null())
            environment.erase("settings");
    }
    // A plugin is keyed by its content, not by where it lies: a rebuilt plugin never answers
    // from evaluations of the old build.
    if (!experiment.environment.pluginHash.empty())
        environment[experiment.environment.type == "python" ? "source" : "plugin"] =
            experiment.environment.pluginHash;
    // Nor is a Python module keyed by the folders it was found in.
    if (experiment.environment.type == "python") {
        environment.erase("path");
        environment.erase("python_path");
    }
    json predicates = json::array();
    for (const auto& p : experiment.predicates.all()) {
        json entry = {p.name, p.feature, p.threshold};
        // Only '>' adds an element: the contexts of '<' predicates, which are all that stores
        // from before '>' hold, keep their hashes.
        if (p.comparison != logic::Comparison::Less)
            entry.push_back(logic::toString(p.comparison));
        predicates.push_back(entry);
    }
    json evaluation = full.at("evaluation");
    evaluation.erase("near_tie_tolerance"); // changes the reported ties, not any evaluation
    // Adds figures beside the wKL without changing it: a stored evaluation without them is
    // re-used, and shows them as not computed.
    evaluation.erase("fidelity");
    // The paper's score keeps the keys of the stores made before the optimality gap existed.
    if (experiment.evaluation.score == ScoreKind::Wkl) {
        evaluation.erase("score");
        evaluation.erase("gap_temperature");
    }
    // The branching settings estimate the gap on simulators only; exact models compute it.
    if (experiment.evaluation.score == ScoreKind::Wkl || experiment.environment.exact()) {
        evaluation.erase("gap_states");
        evaluation.erase("gap_actions");
        evaluation.erase("gap_rollouts");
        evaluation.erase("gap_replicates");
    }
    const json context = {{"method", kMethodVersion},
                          {"environment", environment},
                          {"predicates", predicates},
                          {"reward", full.at("reward")},
                          {"evaluation", evaluation}};
    json learner = full.at("learner");
    learner.erase("seed");

    EvaluationContext c;
    c.contextHash = sha256Hex(context.dump());
    c.learnerHash = sha256Hex(learner.dump());
    c.seed = experiment.learner.type == "soft-vi"
                 ? 0
                 : static_cast<std::int64_t>(experiment.learner.seed);
    const auto policy = policyOverride ? policyOverride : experiment.target.policy;
    if (policy) {
        c.targetHash = sha256Hex("policy:" + sha256OfFile(*policy));
    } else {
        json trainer = full.at("target").value("learner", full.at("learner"));
        if (trainer.value("type", std::string()) == "soft-vi")
            trainer.erase("seed");
        const json target = {{"spec", experiment.target.spec.value_or("")}, {"learner", trainer}};
        c.targetHash = sha256Hex("spec:" + target.dump());
    }
    return c;
}

std::string runHash(const std::string& command, const Experiment& experiment,
                    const EvaluationContext& context)
{
    const json run = {{"command", command},
                      {"context", context.contextHash},
                      {"learner", context.learnerHash},
                      {"target", context.targetHash},
                      {"seed", context.seed},
                      {"search", toJson(experiment).at("search")}};
    return sha256Hex(run.dump());
}

RunStore::RunHandle RunStore::beginRun(const RunResult& base, const EvaluationContext& context,
                                       const std::string& hash)
{
    std::lock_guard lock(m_mutex);
    const std::string doing = "starting a run";
    Transaction t(*m_db, doing);
    const std::string experimentText = base.experiment.dump();
    const std::string experimentHash = sha256Hex(experimentText);
    Statement(*m_db, "INSERT OR IGNORE INTO experiments(hash, name, json) VALUES(?, ?, ?)", doing)
        .bind(1, experimentHash)
        .bind(2, base.experiment.value("name", std::string()))
        .bind(3, experimentText)
        .run();
    Statement findExperiment(*m_db, "SELECT id FROM experiments WHERE hash = ?", doing);
    findExperiment.bind(1, experimentHash).step();
    const std::int64_t experimentId = findExperiment.integer(0);

    Statement insertTarget(
        *m_db, "INSERT OR IGNORE INTO targets(hash, description, spec) VALUES(?, ?, ?)", doing);
    insertTarget.bind(1, context.targetHash).bind(2, base.targetDescription);
    if (base.targetSpec)
        insertTarget.bind(3, logic::canonicalString(*base.targetSpec, base.predicateNames));
    else
        insertTarget.bindNull(3);
    insertTarget.run();
    Statement findTarget(*m_db, "SELECT id FROM targets WHERE hash = ?", doing);
    findTarget.bind(1, context.targetHash).step();
    const std::int64_t targetId = findTarget.integer(0);

    const std::string now = nowUtc();
    const std::string host = hostName();
    const std::int64_t pid = getpid();
    Statement unfinished(
        *m_db,
        "SELECT id, status, pid, host FROM runs WHERE hash = ? AND status != 'finished' "
        "ORDER BY id DESC",
        doing);
    unfinished.bind(1, hash);
    std::int64_t resume = 0;
    while (unfinished.step()) {
        // A run another live process is working on is not taken over.
        const bool busyElsewhere = unfinished.text(1) == "running" && unfinished.text(3) == host &&
                                   unfinished.integer(2) != pid &&
                                   processAlive(unfinished.integer(2));
        if (!busyElsewhere) {
            resume = unfinished.integer(0);
            break;
        }
    }
    RunHandle handle;
    if (resume) {
        Statement(*m_db,
                  "UPDATE runs SET status = 'running', pid = ?, host = ?, updated = ?, threads = ? "
                  "WHERE id = ?",
                  doing)
            .bind(1, pid)
            .bind(2, host)
            .bind(3, now)
            .bind(4, base.threads)
            .bind(5, resume)
            .run();
        handle = {resume, true};
    } else {
        Statement(
            *m_db,
            "INSERT INTO runs(hash, command, experiment_id, target_id, context_hash, learner_hash, "
            "target_hash, seed, status, pid, host, started, updated, threads, space_strings, "
            "space_classes) "
            "VALUES(?, ?, ?, ?, ?, ?, ?, ?, 'running', ?, ?, ?, ?, ?, ?, ?)",
            doing)
            .bind(1, hash)
            .bind(2, base.command)
            .bind(3, experimentId)
            .bind(4, targetId)
            .bindContext(5, context)
            .bind(9, pid)
            .bind(10, host)
            .bind(11, now)
            .bind(12, now)
            .bind(13, base.threads)
            .bind(14, base.spaceStrings)
            .bind(15, base.spaceClasses)
            .run();
        handle = {sqlite3_last_insert_rowid(m_db->handle), false};
    }
    t.commit();
    return handle;
}

void RunStore::finishRun(std::int64_t run, RunStatus status, double wallSeconds,
                         const std::optional<search::Landscape>& landscape)
{
    std::lock_guard lock(m_mutex);
    Statement s(
        *m_db,
        "UPDATE runs SET status = ?, updated = ?, wall_seconds = ?, landscape = ? WHERE id = ?",
        "finishing the run");
    s.bind(1, std::string(toString(status))).bind(2, nowUtc()).bind(3, wallSeconds);
    if (landscape)
        s.bind(4, landscapeJson(*landscape).dump());
    else
        s.bindNull(4);
    s.bind(5, run).run();
}

std::unordered_map<logic::CanonicalKey, CandidateEvaluation, logic::CanonicalKeyHash>
RunStore::evaluations(const EvaluationContext& context, const std::vector<std::string>& names) const
{
    std::lock_guard lock(m_mutex);
    Statement s(
        *m_db,
        "SELECT e.id, e.data, c.residuals, c.steps, c.returns FROM evaluations e "
        "LEFT JOIN learning_curves c ON c.evaluation_id = e.id "
        "WHERE e.context_hash = ? AND e.learner_hash = ? AND e.target_hash = ? AND e.seed = ?",
        "reading stored evaluations");
    s.bindContext(1, context);
    std::unordered_map<logic::CanonicalKey, CandidateEvaluation, logic::CanonicalKeyHash> out;
    while (s.step()) {
        CandidateEvaluation e = storedEvaluation(m_db->file, s.integer(0), s.text(1), names,
                                                 s.floats(2), s.floats(3), s.floats(4));
        out.emplace(e.key, std::move(e));
    }
    return out;
}

std::int64_t RunStore::insertEvaluation(const EvaluationContext& context,
                                        const CandidateEvaluation& e,
                                        const std::vector<std::string>& names,
                                        const std::string& doing)
{
    // Another process may have stored the same candidate meanwhile; its numbers are the same.
    Statement(*m_db,
              "INSERT OR IGNORE INTO evaluations(context_hash, learner_hash, target_hash, seed, "
              "candidate, spec, "
              "wkl, passed_filter, data, created) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
              doing)
        .bindContext(1, context)
        .bind(5, e.key.toHex())
        .bind(6, e.spec)
        .bind(7, e.rankedScore()) // what the run ranks by: its best is a query
        .bind(8, e.passedFilter ? 1 : 0)
        .bind(9, evaluationJson(e, names).dump())
        .bind(10, nowUtc())
        .run();
    Statement find(*m_db,
                   "SELECT id FROM evaluations WHERE context_hash = ? AND learner_hash = ? AND "
                   "target_hash = ? "
                   "AND seed = ? AND candidate = ?",
                   doing);
    find.bindContext(1, context).bind(5, e.key.toHex());
    if (!find.step())
        throw StoreError(m_db->file + ": the evaluation of " + e.spec +
                         " vanished while it was stored");
    const std::int64_t id = find.integer(0);
    if (!e.residuals.empty() || !e.curveSteps.empty())
        Statement(*m_db,
                  "INSERT OR IGNORE INTO learning_curves(evaluation_id, residuals, steps, returns) "
                  "VALUES(?, ?, ?, ?)",
                  doing)
            .bind(1, id)
            .bindBlob(2, floatsBlob(e.residuals))
            .bindBlob(3, floatsBlob(e.curveSteps))
            .bindBlob(4, floatsBlob(e.curveReturns))
            .run();
    // Stored, so nobody needs to compute it any more: whoever held the claim is done.
    Statement(*m_db,
              "DELETE FROM claims WHERE context_hash = ? AND learner_hash = ? AND target_hash = ? "
              "AND seed = ? AND candidate = ?",
              doing)
        .bindContext(1, context)
        .bind(5, e.key.toHex())
        .run();
    return id;
}

void RunStore::addEvaluation(std::int64_t run, const EvaluationContext& context,
                             const CandidateEvaluation& e, const std::vector<std::string>& names)
{
    std::lock_guard lock(m_mutex);
    const std::string doing = "storing the evaluation of " + e.spec;
    Transaction t(*m_db, doing);
    const std::int64_t id = insertEvaluation(context, e, names, doing);
    Statement(*m_db, "INSERT OR IGNORE INTO run_evaluations(run_id, evaluation_id) VALUES(?, ?)",
              doing)
        .bind(1, run)
        .bind(2, id)
        .run();
    Statement(*m_db, "UPDATE runs SET updated = ? WHERE id = ?", doing)
        .bind(1, nowUtc())
        .bind(2, run)
        .run();
    t.commit();
}

std::optional<CandidateEvaluation> RunStore::evaluation(const EvaluationContext& context,
                                                        const logic::CanonicalKey& key,
                                                        const std::vector<std::string>& names) const
{
    std::lock_guard lock(m_mutex);
    Statement s(*m_db,
                "SELECT e.id, e.data, c.residuals, c.steps, c.returns FROM evaluations e "
                "LEFT JOIN learning_curves c ON c.evaluation_id = e.id "
                "WHERE e.context_hash = ? AND e.learner_hash = ? AND e.target_hash = ? AND "
                "e.seed = ? AND e.candidate = ?",
                "reading a stored evaluation");
    s.bindContext(1, context).bind(5, key.toHex());
    if (!s.step())
        return std::nullopt;
    return storedEvaluation(m_db->file, s.integer(0), s.text(1), names, s.floats(2), s.floats(3),
                            s.floats(4));
}

void RunStore::keepEvaluation(const EvaluationContext& context, const CandidateEvaluation& e,
                              const std::vector<std::string>& names)
{
    std::lock_guard lock(m_mutex);
    const std::string doing = "storing the evaluation of " + e.spec;
    Transaction t(*m_db, doing);
    insertEvaluation(context, e, names, doing);
    t.commit();
}

void RunStore::linkEvaluations(std::int64_t run, const EvaluationContext& context,
                               const std::vector<logic::CanonicalKey>& keys)
{
    if (keys.empty())
        return;
    std::lock_guard lock(m_mutex);
    const std::string doing = "recording the run's candidates";
    Transaction t(*m_db, doing);
    Statement link(*m_db,
                   "INSERT OR IGNORE INTO run_evaluations(run_id, evaluation_id) SELECT ?, id FROM "
                   "evaluations "
                   "WHERE context_hash = ? AND learner_hash = ? AND target_hash = ? AND seed = ? "
                   "AND candidate = ?",
                   doing);
    for (const auto& k : keys)
        link.bind(1, run).bindContext(2, context).bind(6, k.toHex()).run();
    t.commit();
}

void RunStore::saveTrace(std::int64_t run, int start, int steps, bool finished,
                         const std::string& traceJson)
{
    std::lock_guard lock(m_mutex);
    Statement(*m_db,
              "INSERT OR REPLACE INTO search_traces(run_id, start, steps, finished, data) "
              "VALUES(?, ?, ?, ?, ?)",
              "storing search " + std::to_string(start + 1))
        .bind(1, run)
        .bind(2, start)
        .bind(3, steps)
        .bind(4, finished ? 1 : 0)
        .bind(5, traceJson)
        .run();
}

void RunStore::saveBreakdown(const EvaluationContext& context, const logic::CanonicalKey& key,
                             const search::StateBreakdown& b)
{
    const json data = {{"states", b.states},
                       {"weight", b.weight},
                       {"kl", b.kl},
                       {"contribution", b.contribution},
                       {"target", b.targetProbabilities},
                       {"candidate", b.candidateProbabilities}};
    std::lock_guard lock(m_mutex);
    Statement(
        *m_db,
        "INSERT OR REPLACE INTO breakdowns(evaluation_id, data) SELECT id, ? FROM evaluations "
        "WHERE context_hash = ? AND learner_hash = ? AND target_hash = ? AND seed = ? AND "
        "candidate = ?",
        "storing a per-state breakdown")
        .bind(1, data.dump())
        .bindContext(2, context)
        .bind(6, key.toHex())
        .run();
}

std::optional<search::StateBreakdown> RunStore::breakdown(const EvaluationContext& context,
                                                          const logic::CanonicalKey& key) const
{
    std::lock_guard lock(m_mutex);
    Statement s(
        *m_db,
        "SELECT b.data FROM breakdowns b JOIN evaluations e ON e.id = b.evaluation_id "
        "WHERE e.context_hash = ? AND e.learner_hash = ? AND e.target_hash = ? AND e.seed = ? "
        "AND e.candidate = ?",
        "reading a per-state breakdown");
    s.bindContext(1, context).bind(5, key.toHex());
    if (!s.step())
        return std::nullopt;
    try {
        const json j = json::parse(s.text(0));
        search::StateBreakdown b;
        b.states = j.at("states").get<std::vector<int>>();
        b.weight = j.at("weight").get<std::vector<double>>();
        b.kl = j.at("kl").get<std::vector<double>>();
        b.contribution = j.at("contribution").get<std::vector<double>>();
        b.targetProbabilities = j.at("target").get<std::vector<std::vector<double>>>();
        b.candidateProbabilities = j.at("candidate").get<std::vector<std::vector<double>>>();
        return b;
    } catch (const json::exception&) {
        throw StoreError(m_db->file + ": a stored per-state breakdown is damaged");
    }
}

namespace {

// The run's answer among the exact twins of its lowest wKL (search::answerOf's rule: fewest
// literals, then the canonical string); `fallback` when the stored specs do not parse.
std::string simplestTwin(const RunStore::Db& db, std::int64_t run, double wkl,
                         const std::string& fallback)
{
    Statement names(db,
                    "SELECT x.json FROM runs r JOIN experiments x ON x.id = r.experiment_id "
                    "WHERE r.id = ?",
                    "listing the runs");
    names.bind(1, run);
    if (!names.step())
        return fallback;
    std::vector<std::string> predicates;
    try {
        // Kept in a variable: a range-for over a member of a temporary would dangle.
        const json experiment = json::parse(names.text(0));
        for (const auto& p : experiment.at("predicates"))
            predicates.push_back(p.at("name").get<std::string>());
    } catch (const json::exception&) {
        return fallback;
    }
    Statement twins(db,
                    "SELECT e.spec FROM run_evaluations re JOIN evaluations e ON e.id = "
                    "re.evaluation_id WHERE re.run_id = ? AND e.passed_filter = 1 AND e.wkl <= ?",
                    "listing the runs");
    twins.bind(1, run).bind(2, search::twinLimit(wkl));
    std::string best = fallback;
    int fewest = std::numeric_limits<int>::max();
    const auto set = logic::PredicateSet::fromNames(predicates);
    while (twins.step()) {
        const std::string spec = twins.text(0);
        try {
            const auto e = logic::parseExplanation(spec, set);
            const int literals = e.countIn(logic::Part::F) + e.countIn(logic::Part::G);
            if (literals < fewest || (literals == fewest && spec < best)) {
                fewest = literals;
                best = spec;
            }
        } catch (const logic::ParseError&) {
        }
    }
    return best;
}

} // namespace

std::vector<RunSummary> RunStore::runs() const
{
    std::lock_guard lock(m_mutex);
    Statement s(
        *m_db,
        "SELECT r.id, r.command, x.name, r.status, r.pid, r.host, r.started, r.updated, "
        "r.wall_seconds, "
        "r.threads, t.spec, "
        "(SELECT count(*) FROM run_evaluations re WHERE re.run_id = r.id), "
        "(SELECT count(*) FROM search_traces st WHERE st.run_id = r.id), "
        "(SELECT e.spec FROM run_evaluations re JOIN evaluations e ON e.id = re.evaluation_id "
        " WHERE re.run_id = r.id AND e.passed_filter = 1 ORDER BY e.wkl, e.spec LIMIT 1), "
        "(SELECT min(e.wkl) FROM run_evaluations re JOIN evaluations e ON e.id = re.evaluation_id "
        " WHERE re.run_id = r.id AND e.passed_filter = 1) "
        "FROM runs r JOIN experiments x ON x.id = r.experiment_id JOIN targets t ON t.id = "
        "r.target_id "
        "ORDER BY r.id",
        "listing the runs");
    std::vector<RunSummary> out;
    const std::string host = hostName();
    while (s.step()) {
        RunSummary r;
        r.id = s.integer(0);
        r.command = s.text(1);
        r.experimentName = s.text(2);
        r.status = statusFromString(s.text(3));
        if (r.status == RunStatus::Running && s.text(5) == host && !processAlive(s.integer(4)))
            r.status = RunStatus::Interrupted;
        r.started = s.text(6);
        r.updated = s.text(7);
        r.wallSeconds = s.real(8);
        r.threads = static_cast<int>(s.integer(9));
        r.targetSpec = s.text(10);
        r.evaluations = static_cast<int>(s.integer(11));
        r.searches = static_cast<int>(s.integer(12));
        r.best = s.text(13);
        r.bestWkl = s.real(14);
        if (!r.best.empty())
            r.best = simplestTwin(*m_db, r.id, r.bestWkl, r.best);
        out.push_back(std::move(r));
    }
    return out;
}

bool isSqliteFile(const std::filesystem::path& file)
{
    static constexpr char kHeader[] = "SQLite format 3"; // and its terminating zero: 16 bytes
    std::ifstream in(file, std::ios::binary);
    char head[sizeof kHeader] = {};
    return in.read(head, sizeof head) && std::memcmp(head, kHeader, sizeof kHeader) == 0;
}

RunResult RunStore::loadRun(std::int64_t id) const
{
    std::lock_guard lock(m_mutex);
    const std::string where = m_db->file + ": run " + std::to_string(id);
    Statement s(
        *m_db,
        "SELECT r.command, x.json, t.description, t.spec, r.space_strings, r.space_classes, "
        "r.threads, "
        "r.wall_seconds, r.landscape FROM runs r JOIN experiments x ON x.id = r.experiment_id "
        "JOIN targets t ON t.id = r.target_id WHERE r.id = ?",
        "reading run " + std::to_string(id));
    s.bind(1, id);
    if (!s.step())
        throw StoreError(m_db->file + ": no run " + std::to_string(id) + " (ltlens-cli runs " +
                         m_db->file + " lists them)");
    RunResult run;
    run.command = s.text(0);
    try {
        run.experiment = json::parse(s.text(1));
    } catch (const json::exception&) {
        throw StoreError(where + ": the stored experiment is damaged (not JSON)");
    }
    checkStoredExperiment(run.experiment, where);
    for (const auto& p : run.experiment["predicates"])
        run.predicateNames.push_back(p["name"].get<std::string>());
    run.targetDescription = s.text(2);
    if (!s.isNull(3)) {
        try {
            run.targetSpec = logic::parseExplanation(
                s.text(3), logic::PredicateSet::fromNames(run.predicateNames));
        } catch (const logic::ParseError& e) {
            throw StoreError(where + ": target spec: " + e.what());
        }
    }
    run.spaceStrings = s.integer(4);
    run.spaceClasses = static_cast<int>(s.integer(5));
    run.threads = static_cast<int>(s.integer(6));
    run.wallSeconds = s.real(7);
    const std::string landscape = s.isNull(8) ? std::string() : s.text(8);

    Statement e(*m_db,
                "SELECT ev.id, ev.data, c.residuals, c.steps, c.returns FROM run_evaluations re "
                "JOIN evaluations ev ON ev.id = re.evaluation_id "
                "LEFT JOIN learning_curves c ON c.evaluation_id = ev.id WHERE re.run_id = ?",
                "reading run " + std::to_string(id));
    e.bind(1, id);
    while (e.step())
        run.evaluations.push_back(storedEvaluation(where, e.integer(0), e.text(1),
                                                   run.predicateNames, e.floats(2), e.floats(3),
                                                   e.floats(4)));
    search::rankEvaluations(run.evaluations);

    Statement traces(*m_db, "SELECT start, data FROM search_traces WHERE run_id = ? ORDER BY start",
                     "reading run " + std::to_string(id));
    traces.bind(1, id);
    while (traces.step()) {
        const std::string at = where + ": search " + std::to_string(traces.integer(0) + 1);
        run.searches.push_back(fromStored(at, [&] {
            return traceFromJson(json::parse(traces.text(1)), run.predicateNames, at + ": data");
        }));
    }
    run.answer = answerOfRead(run);
    if (!landscape.empty()) {
        run.landscape = fromStored(
            where,
            [&] {
                return landscapeFromJson(json::parse(landscape), run.predicateNames,
                                         where + ": landscape");
            },
            "the stored landscape is damaged");
        run.landscape->best = run.answer.best;
    }
    return run;
}

} // namespace ltlens::store
