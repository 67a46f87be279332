#pragma once
// The SQLite plumbing of the run store, shared by its source files; not part of the store's
// interface.
#include "run_store.h"

#include <cstdint>
#include <string>
#include <vector>

#include <sqlite3.h>

namespace ltlens::store {

// "LTLS": marks our files, so that another program's SQLite database is refused, not migrated.
inline constexpr int kApplicationId = 0x4C544C53;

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

namespace sql {

std::string nowUtc();
std::string hostName();
bool processAlive(std::int64_t pid);
std::vector<float> blobFloats(const void* data, int bytes);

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

std::int64_t pragmaInt(const RunStore::Db& db, const char* pragma);

} // namespace sql

} // namespace ltlens::store
