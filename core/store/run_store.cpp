#include "run_store.h"

#include "logic/parser.h"
#include "logic/printers.h"
#include "run_json.h"
#include "search/search_runner.h"
#include "util/sha256.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>

#include <sqlite3.h>
#include <unistd.h>

namespace ltlens::store {

using nlohmann::json;
using search::CandidateEvaluation;

namespace {

// Bumped when a change to the evaluator alters the numbers of an evaluation, so that a store
// written by an older build is not re-used for them.
constexpr int kMethodVersion = 1;
// "LTLS": marks our files, so that another program's SQLite database is refused, not migrated.
constexpr int kApplicationId = 0x4C544C53;

// Schema steps: kMigrations[v] takes a store from version v to v + 1.
const char* const kMigrations[] = {
    R"sql(
CREATE TABLE experiments(
    id INTEGER PRIMARY KEY,
    hash TEXT NOT NULL UNIQUE,
    name TEXT NOT NULL,
    json TEXT NOT NULL);
CREATE TABLE targets(
    id INTEGER PRIMARY KEY,
    hash TEXT NOT NULL UNIQUE,
    description TEXT NOT NULL,
    spec TEXT);
CREATE TABLE evaluations(
    id INTEGER PRIMARY KEY,
    context_hash TEXT NOT NULL,
    learner_hash TEXT NOT NULL,
    target_hash TEXT NOT NULL,
    seed INTEGER NOT NULL,
    candidate TEXT NOT NULL,
    spec TEXT NOT NULL,
    wkl REAL NOT NULL,
    passed_filter INTEGER NOT NULL,
    data TEXT NOT NULL,
    created TEXT NOT NULL,
    UNIQUE(context_hash, learner_hash, target_hash, seed, candidate));
CREATE TABLE learning_curves(
    evaluation_id INTEGER PRIMARY KEY REFERENCES evaluations(id) ON DELETE CASCADE,
    residuals BLOB,
    steps BLOB,
    returns BLOB);
CREATE TABLE breakdowns(
    evaluation_id INTEGER PRIMARY KEY REFERENCES evaluations(id) ON DELETE CASCADE,
    data TEXT NOT NULL);
CREATE TABLE runs(
    id INTEGER PRIMARY KEY,
    hash TEXT NOT NULL,
    command TEXT NOT NULL,
    experiment_id INTEGER NOT NULL REFERENCES experiments(id),
    target_id INTEGER NOT NULL REFERENCES targets(id),
    context_hash TEXT NOT NULL,
    learner_hash TEXT NOT NULL,
    target_hash TEXT NOT NULL,
    seed INTEGER NOT NULL,
    status TEXT NOT NULL,
    pid INTEGER NOT NULL,
    host TEXT NOT NULL,
    started TEXT NOT NULL,
    updated TEXT NOT NULL,
    wall_seconds REAL NOT NULL DEFAULT 0,
    threads INTEGER NOT NULL,
    space_strings INTEGER NOT NULL,
    space_classes INTEGER NOT NULL,
    landscape TEXT);
CREATE INDEX runs_by_hash ON runs(hash);
CREATE TABLE run_evaluations(
    run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
    evaluation_id INTEGER NOT NULL REFERENCES evaluations(id),
    PRIMARY KEY(run_id, evaluation_id)) WITHOUT ROWID;
CREATE TABLE search_traces(
    run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
    start INTEGER NOT NULL,
    steps INTEGER NOT NULL,
    finished INTEGER NOT NULL,
    data TEXT NOT NULL,
    PRIMARY KEY(run_id, start));
)sql",
    // Claims let several processes share the work of one space: whoever computes a candidate
    // holds its claim, renewed while it computes; an expired one is taken over.
    R"sql(
CREATE TABLE claims(
    context_hash TEXT NOT NULL,
    learner_hash TEXT NOT NULL,
    target_hash TEXT NOT NULL,
    seed INTEGER NOT NULL,
    candidate TEXT NOT NULL,
    owner TEXT NOT NULL,
    expires INTEGER NOT NULL,
    PRIMARY KEY(context_hash, learner_hash, target_hash, seed, candidate)) WITHOUT ROWID;
CREATE INDEX claims_by_owner ON claims(owner);
)sql",
};
static_assert(std::size(kMigrations) == RunStore::kSchemaVersion);

std::string nowUtc()
{
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

std::string hostName()
{
    char buf[256] = {};
    if (gethostname(buf, sizeof buf - 1) != 0)
        return "?";
    return buf;
}

bool processAlive(std::int64_t pid)
{
    if (pid <= 0)
        return false;
    return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// Claim owners are "PID@HOST#TAG" (claimOwner()).
bool ownerIsGone(const std::string& owner)
{
    const auto at = owner.find('@');
    const auto hash = owner.find('#', at == std::string::npos ? 0 : at);
    if (at == std::string::npos || hash == std::string::npos)
        return false;
    if (owner.substr(at + 1, hash - at - 1) != hostName())
        return false;
    try {
        return !processAlive(std::stoll(owner.substr(0, at)));
    } catch (const std::exception&) {
        return false;
    }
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

template <typename T>
std::string floatsBlob(const std::vector<T>& v)
{
    return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

std::vector<float> blobFloats(const void* data, int bytes)
{
    std::vector<float> out(static_cast<size_t>(bytes) / sizeof(float));
    if (!out.empty())
        std::memcpy(out.data(), data, out.size() * sizeof(float));
    return out;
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

std::string claimOwner(const std::string& tag)
{
    return std::to_string(getpid()) + "@" + hostName() + "#" + tag;
}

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
    if (!experiment.environment.map.empty())
        environment["map"] = sha256OfFile(experiment.environment.map);
    json predicates = json::array();
    for (const auto& p : experiment.predicates.all())
        predicates.push_back({p.name, p.feature, p.threshold});
    json evaluation = full.at("evaluation");
    evaluation.erase("near_tie_tolerance"); // changes the reported ties, not any evaluation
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

// ---- SQLite plumbing -------------------------------------------------------------------------

struct RunStore::Db {
    sqlite3* handle = nullptr;
    std::string file;
    ~Db()
    {
        if (handle)
            sqlite3_close_v2(handle);
    }

    [[noreturn]] void fail(int code, const std::string& doing) const
    {
        const int primary = code & 0xff;
        std::string why = handle ? sqlite3_errmsg(handle) : sqlite3_errstr(code);
        if (primary == SQLITE_FULL)
            throw StoreError(file + ": the disk is full (" + why + ") while " + doing +
                             "; everything stored before is intact");
        if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT)
            throw StoreError(file + ": not a readable ltlens run store (" + why +
                             "); the file was left as it is");
        if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED)
            throw StoreError(file + ": locked by another process for too long while " + doing);
        if (primary == SQLITE_READONLY || primary == SQLITE_CANTOPEN || primary == SQLITE_PERM)
            throw StoreError(file + ": cannot write (" + why + ") while " + doing);
        throw StoreError(file + ": " + why + " while " + doing);
    }

    void exec(const char* sql, const std::string& doing) const
    {
        const int rc = sqlite3_exec(handle, sql, nullptr, nullptr, nullptr);
        if (rc != SQLITE_OK)
            fail(rc, doing);
    }
};

namespace {

class Statement {
public:
    Statement(const RunStore::Db& db, const char* sql, std::string doing)
        : m_db(db)
        , m_doing(std::move(doing))
    {
        const int rc = sqlite3_prepare_v2(db.handle, sql, -1, &m_stmt, nullptr);
        if (rc != SQLITE_OK)
            db.fail(rc, m_doing);
    }
    ~Statement() { sqlite3_finalize(m_stmt); }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;

    Statement& bind(int i, const std::string& v)
    {
        check(sqlite3_bind_text(m_stmt, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
        return *this;
    }
    Statement& bind(int i, std::int64_t v)
    {
        check(sqlite3_bind_int64(m_stmt, i, v));
        return *this;
    }
    Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
    Statement& bind(int i, double v)
    {
        check(sqlite3_bind_double(m_stmt, i, v));
        return *this;
    }
    Statement& bindBlob(int i, const std::string& bytes)
    {
        check(sqlite3_bind_blob(m_stmt, i, bytes.data(), static_cast<int>(bytes.size()),
                                SQLITE_TRANSIENT));
        return *this;
    }
    // The four key columns of an evaluation context, from parameter `first` on.
    Statement& bindContext(int first, const EvaluationContext& c)
    {
        return bind(first, c.contextHash)
            .bind(first + 1, c.learnerHash)
            .bind(first + 2, c.targetHash)
            .bind(first + 3, c.seed);
    }
    Statement& bindNull(int i)
    {
        check(sqlite3_bind_null(m_stmt, i));
        return *this;
    }
    // True while there is a row.
    bool step()
    {
        const int rc = sqlite3_step(m_stmt);
        if (rc == SQLITE_ROW)
            return true;
        if (rc == SQLITE_DONE)
            return false;
        m_db.fail(rc, m_doing);
    }
    void run()
    {
        while (step()) {
        }
        sqlite3_reset(m_stmt);
    }
    std::int64_t integer(int col) const { return sqlite3_column_int64(m_stmt, col); }
    double real(int col) const { return sqlite3_column_double(m_stmt, col); }
    bool isNull(int col) const { return sqlite3_column_type(m_stmt, col) == SQLITE_NULL; }
    std::string text(int col) const
    {
        const auto* p = sqlite3_column_text(m_stmt, col);
        return p ? std::string(reinterpret_cast<const char*>(p),
                               static_cast<size_t>(sqlite3_column_bytes(m_stmt, col)))
                 : std::string();
    }
    std::vector<float> floats(int col) const
    {
        return blobFloats(sqlite3_column_blob(m_stmt, col), sqlite3_column_bytes(m_stmt, col));
    }

private:
    void check(int rc)
    {
        if (rc != SQLITE_OK)
            m_db.fail(rc, m_doing);
    }
    const RunStore::Db& m_db;
    sqlite3_stmt* m_stmt = nullptr;
    std::string m_doing;
};

// BEGIN IMMEDIATE takes the write lock up front, so two processes never deadlock upgrading a
// read lock; without commit() the destructor rolls back.
class Transaction {
public:
    Transaction(const RunStore::Db& db, const std::string& doing)
        : m_db(db)
        , m_doing(doing)
    {
        db.exec("BEGIN IMMEDIATE", doing);
    }
    ~Transaction()
    {
        if (!m_done)
            sqlite3_exec(m_db.handle, "ROLLBACK", nullptr, nullptr, nullptr);
    }
    void commit()
    {
        m_db.exec("COMMIT", m_doing);
        m_done = true;
    }

private:
    const RunStore::Db& m_db;
    std::string m_doing;
    bool m_done = false;
};

std::int64_t pragmaInt(const RunStore::Db& db, const char* pragma)
{
    Statement s(db, pragma, "reading the store header");
    return s.step() ? s.integer(0) : 0;
}

} // namespace

namespace {

// The tables and columns each schema version has, checked before anything writes to a store
// that claims to be ours: a file with our mark but another shape is refused, not "migrated".
struct TableShape {
    const char* table;
    int since; // the schema version that added the table
    std::vector<const char*> columns;
};
const std::vector<TableShape>& tableShapes()
{
    static const std::vector<TableShape> shapes = {
        {"experiments", 1, {"id", "hash", "name", "json"}},
        {"targets", 1, {"id", "hash", "description", "spec"}},
        {"evaluations",
         1,
         {"id", "context_hash", "learner_hash", "target_hash", "seed", "candidate", "spec", "wkl",
          "passed_filter", "data", "created"}},
        {"learning_curves", 1, {"evaluation_id", "residuals", "steps", "returns"}},
        {"breakdowns", 1, {"evaluation_id", "data"}},
        {"runs",
         1,
         {"id", "hash", "command", "experiment_id", "target_id", "context_hash", "learner_hash",
          "target_hash", "seed", "status", "pid", "host", "started", "updated", "wall_seconds",
          "threads", "space_strings", "space_classes", "landscape"}},
        {"run_evaluations", 1, {"run_id", "evaluation_id"}},
        {"search_traces", 1, {"run_id", "start", "steps", "finished", "data"}},
        {"claims",
         2,
         {"context_hash", "learner_hash", "target_hash", "seed", "candidate", "owner", "expires"}},
    };
    return shapes;
}

// Empty when the store has every table and column of `version`, else what is missing.
std::string schemaProblem(const RunStore::Db& db, std::int64_t version)
{
    for (const auto& shape : tableShapes()) {
        if (shape.since > version)
            continue;
        Statement info(db, ("PRAGMA table_info(" + std::string(shape.table) + ")").c_str(),
                       "checking the store's schema");
        std::vector<std::string> have;
        while (info.step())
            have.push_back(info.text(1));
        if (have.empty())
            return std::string("no table ") + shape.table;
        for (const char* column : shape.columns)
            if (std::find(have.begin(), have.end(), column) == have.end())
                return std::string("table ") + shape.table + " has no column " + column;
    }
    return {};
}

// A URI for SQLite's immutable mode; the path is percent-encoded so that '?', '#' and '%' in a
// file name stay part of it.
std::string immutableUri(const std::string& path)
{
    // An absolute path gets an empty authority ("file:///..."), so that "//x" is no host name.
    std::string uri = path.rfind('/', 0) == 0 ? "file://" : "file:";
    for (const unsigned char c : path) {
        if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_' || c == '~') {
            uri += static_cast<char>(c);
        } else {
            char buf[4];
            std::snprintf(buf, sizeof buf, "%%%02X", c);
            uri += buf;
        }
    }
    return uri + "?immutable=1";
}

// Bytes 18 and 19 of an SQLite header are 2 in WAL mode.
bool headerSaysWal(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    char header[20] = {};
    return in.read(header, sizeof header) && header[18] == 2 && header[19] == 2;
}

bool needsWrite(int code)
{
    const int primary = code & 0xff;
    return primary == SQLITE_READONLY || primary == SQLITE_CANTOPEN || primary == SQLITE_PERM;
}

} // namespace

void RunStore::openReadOnly()
{
    // A WAL store needs its -shm file even to be read; in a folder or file nobody may write, or
    // when no -wal file exists (no process has the store open, so every commit is in the main
    // file), it is read in immutable mode instead, which creates no file next to it.
    const bool hasWal = std::filesystem::exists(m_db->file + "-wal");
    auto open = [&](bool immutable) {
        if (m_db->handle)
            sqlite3_close_v2(m_db->handle);
        m_db->handle = nullptr;
        const std::string name = immutable ? immutableUri(m_db->file) : m_db->file;
        const int rc = sqlite3_open_v2(name.c_str(), &m_db->handle,
                                       SQLITE_OPEN_READONLY | SQLITE_OPEN_FULLMUTEX |
                                           (immutable ? SQLITE_OPEN_URI : 0),
                                       nullptr);
        if (rc == SQLITE_OK)
            sqlite3_extended_result_codes(m_db->handle, 1);
        return rc;
    };
    if (!hasWal && headerSaysWal(m_file)) {
        if (const int rc = open(true); rc != SQLITE_OK)
            m_db->fail(rc, "opening it");
        return;
    }
    int rc = open(false);
    if (rc == SQLITE_OK)
        rc = sqlite3_exec(m_db->handle, "SELECT count(*) FROM sqlite_schema", nullptr, nullptr,
                          nullptr);
    if (rc != SQLITE_OK && needsWrite(rc))
        rc = open(true);
    if (rc != SQLITE_OK)
        m_db->fail(rc, "opening it");
}

void RunStore::checkHeader(std::int64_t tables, std::int64_t application,
                           std::int64_t version) const
{
    const std::string untouched = "; the file was left as it is";
    if (tables > 0 && application != kApplicationId)
        throw StoreError(m_db->file +
                         ": an SQLite database of another program, not an ltlens run store" +
                         untouched);
    if (version < 0)
        throw StoreError(m_db->file + ": an unknown store schema version " +
                         std::to_string(version) + untouched);
    if (version > kSchemaVersion)
        throw StoreError(m_db->file + ": written by a newer ltlens (store schema " +
                         std::to_string(version) + "; this build reads up to " +
                         std::to_string(kSchemaVersion) + ")" + untouched);
    if (version == 0 && (tables > 0 || application == kApplicationId))
        throw StoreError(m_db->file +
                         ": marked as an ltlens run store but without a schema "
                         "version" +
                         untouched);
    if (version > 0) {
        const std::string problem = schemaProblem(*m_db, version);
        if (!problem.empty())
            throw StoreError(m_db->file + ": not the tables of an ltlens run store of schema " +
                             std::to_string(version) + " (" + problem + ")" + untouched);
    }
    if (tables > 0) {
        Statement check(*m_db, "PRAGMA quick_check", "checking the store");
        std::string problems;
        while (check.step()) {
            const std::string line = check.text(0);
            if (line != "ok" && problems.size() < 200)
                problems += (problems.empty() ? "" : "; ") + line;
        }
        if (!problems.empty())
            throw StoreError(m_db->file + ": the store is damaged (" + problems + ")" + untouched);
    }
}

RunStore::RunStore(const std::filesystem::path& file, StoreOptions options)
    : m_file(file)
    , m_options(options)
    , m_db(std::make_unique<Db>())
{
    m_db->file = file.string();
    if (options.readOnly && !std::filesystem::exists(file))
        throw StoreError(m_db->file + ": no such run store");
    if (options.readOnly) {
        openReadOnly();
    } else {
        const int rc = sqlite3_open_v2(
            m_db->file.c_str(), &m_db->handle,
            SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX, nullptr);
        if (rc != SQLITE_OK)
            m_db->fail(rc, "opening it");
        sqlite3_extended_result_codes(m_db->handle, 1);
    }
    sqlite3_busy_timeout(m_db->handle, options.busyTimeoutMs);

    // Read before anything writes (switching to WAL rewrites the header): a file that is not
    // ours, has another shape or is damaged must stay untouched.
    const std::int64_t tables = pragmaInt(*m_db, "SELECT count(*) FROM sqlite_schema");
    const std::int64_t application = pragmaInt(*m_db, "PRAGMA application_id");
    const std::int64_t version = pragmaInt(*m_db, "PRAGMA user_version");
    checkHeader(tables, application, version);
    if (options.readOnly) {
        if (tables == 0)
            throw StoreError(m_db->file + ": not an ltlens run store (it is empty)");
        return;
    }

    m_db->exec("PRAGMA journal_mode=WAL", "switching the store to WAL mode");
    // In WAL mode NORMAL keeps every commit atomic and durable against a process crash (only an
    // OS crash or power cut can lose the last commits), and avoids an fsync per evaluation.
    m_db->exec("PRAGMA synchronous=NORMAL", "configuring the store");
    m_db->exec("PRAGMA foreign_keys=ON", "configuring the store");
    if (options.maxPageCount > 0)
        m_db->exec(("PRAGMA max_page_count=" + std::to_string(options.maxPageCount)).c_str(),
                   "configuring the store");

    Transaction t(*m_db, "creating the store's tables");
    // Another process may have migrated between our first look and the write lock.
    std::int64_t current = pragmaInt(*m_db, "PRAGMA user_version");
    if (current < 0 || current > kSchemaVersion)
        throw StoreError(m_db->file + ": written by a newer ltlens (store schema " +
                         std::to_string(current) + ")");
    for (; current < kSchemaVersion; ++current)
        m_db->exec(kMigrations[current], "updating the store's schema");
    m_db->exec(("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str(),
               "marking the store");
    m_db->exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str(),
               "marking the store");
    t.commit();
}

RunStore::~RunStore() = default;

int RunStore::schemaVersion() const
{
    std::lock_guard lock(m_mutex);
    return static_cast<int>(pragmaInt(*m_db, "PRAGMA user_version"));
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
        .bind(7, e.wkl)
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

RunStore::Claim RunStore::claim(const EvaluationContext& context, const logic::CanonicalKey& key,
                                const std::string& owner, int leaseSeconds)
{
    std::lock_guard lock(m_mutex);
    const std::string doing = "claiming a candidate";
    Transaction t(*m_db, doing);
    Statement stored(*m_db,
                     "SELECT 1 FROM evaluations WHERE context_hash = ? AND learner_hash = ? AND "
                     "target_hash = ? AND seed = ? AND candidate = ?",
                     doing);
    stored.bindContext(1, context).bind(5, key.toHex());
    if (stored.step())
        return Claim::Stored;
    const std::int64_t now = std::time(nullptr);
    Statement held(*m_db,
                   "SELECT owner, expires FROM claims WHERE context_hash = ? AND learner_hash = ? "
                   "AND target_hash = ? AND seed = ? AND candidate = ?",
                   doing);
    held.bindContext(1, context).bind(5, key.toHex());
    // A lease that ran out belongs to a process that died or hangs, and one of a process of
    // this host that is gone is as good as expired: both are taken over.
    if (held.step() && held.text(0) != owner && held.integer(1) > now && !ownerIsGone(held.text(0)))
        return Claim::Busy;
    Statement(*m_db,
              "INSERT OR REPLACE INTO claims(context_hash, learner_hash, target_hash, seed, "
              "candidate, owner, expires) VALUES(?, ?, ?, ?, ?, ?, ?)",
              doing)
        .bindContext(1, context)
        .bind(5, key.toHex())
        .bind(6, owner)
        .bind(7, now + leaseSeconds)
        .run();
    t.commit();
    return Claim::Claimed;
}

void RunStore::renewClaims(const std::string& owner, int leaseSeconds)
{
    std::lock_guard lock(m_mutex);
    Statement(*m_db, "UPDATE claims SET expires = ? WHERE owner = ?", "renewing claims")
        .bind(1, static_cast<std::int64_t>(std::time(nullptr)) + leaseSeconds)
        .bind(2, owner)
        .run();
}

void RunStore::releaseClaim(const EvaluationContext& context, const logic::CanonicalKey& key,
                            const std::string& owner)
{
    std::lock_guard lock(m_mutex);
    Statement(*m_db,
              "DELETE FROM claims WHERE context_hash = ? AND learner_hash = ? AND target_hash = ? "
              "AND seed = ? AND candidate = ? AND owner = ?",
              "releasing a claim")
        .bindContext(1, context)
        .bind(5, key.toHex())
        .bind(6, owner)
        .run();
}

void RunStore::releaseClaims(const std::string& owner)
{
    std::lock_guard lock(m_mutex);
    Statement(*m_db, "DELETE FROM claims WHERE owner = ?", "releasing claims").bind(1, owner).run();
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
        out.push_back(std::move(r));
    }
    return out;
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
    const double tolerance = run.experiment.contains("evaluation")
                                 ? run.experiment["evaluation"].value("near_tie_tolerance", 0.01)
                                 : 0.01;
    run.answer = search::answerOf(run.evaluations, tolerance);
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
