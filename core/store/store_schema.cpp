// Opening a run store: the checks before any write, read-only access, and the migrations.
#include "store_sql.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>

namespace ltlens::store {

using namespace sql;

namespace {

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

} // namespace ltlens::store
