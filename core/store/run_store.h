#pragma once

#include "experiment/experiment.h"
#include "run_result.h"
#include "search/evaluation.h"
#include "util/errors.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace ltlens::store {

// A store that cannot be opened, read or written. The message names the file and says whether
// anything was changed; the CLI reports it like any other bad input.
class StoreError : public InputError {
public:
    using InputError::InputError;
};

// Every input that changes a candidate's numbers. Evaluations are re-used only under an equal
// context, so a changed threshold, map, learner setting or target never brings back stale results.
struct EvaluationContext {
    std::string contextHash; // environment (the map's contents), predicates, reward, evaluation
    std::string learnerHash; // the candidates' learner settings, without the seed
    std::string targetHash;  // the target policy file's contents, or its spec and training settings
    std::int64_t seed = 0;   // RL learners' seed; 0 for soft value iteration, which has none
    friend bool operator==(const EvaluationContext&, const EvaluationContext&) = default;
};
// InputError when the map or the policy file cannot be read.
EvaluationContext
evaluationContext(const Experiment& experiment,
                  const std::optional<std::filesystem::path>& policyOverride = {});
// Identifies a run: the command, the evaluation context and the search settings. A run started
// again with the same hash takes up the unfinished run instead of starting a new one.
std::string runHash(const std::string& command, const Experiment& experiment,
                    const EvaluationContext& context);

// The owner id of this process's claims: its pid and host, so that the claims of a process
// that is gone are taken over at once, and `tag` (random) to tell apart runs and pid reuse.
std::string claimOwner(const std::string& tag);

// Whether `file` starts as an SQLite database does (a run store by any name: the desktop's file
// type goes by content, so a store need not end in .db). No error: false when unreadable.
bool isSqliteFile(const std::filesystem::path& file);

enum class RunStatus { Running, Finished, Stopped, Failed, Interrupted };
const char* toString(RunStatus status);

struct RunSummary {
    std::int64_t id = 0;
    std::string command;
    std::string experimentName;
    RunStatus status = RunStatus::Running;
    std::string started; // UTC, ISO 8601
    std::string updated;
    double wallSeconds = 0.0;
    int threads = 0;
    int evaluations = 0; // candidates the run looked at
    int searches = 0;
    std::string best; // best candidate that passed the filter, empty when none
    double bestWkl = 0.0;
    std::string targetSpec;
};

struct StoreOptions {
    bool readOnly = false;
    int busyTimeoutMs = 30000;     // how long to wait for another process's write
    std::int64_t maxPageCount = 0; // > 0 caps the file (tests use it to simulate a full disk)
};

// One SQLite file (WAL mode) holding experiments, targets, evaluations with their learning
// curves and per-state breakdowns, and runs with their search traces. Every write is its own
// transaction, committed before the call returns, so a crash loses at most the evaluation that
// was running. Safe to call from several threads; several processes may share one file.
class RunStore {
public:
    static constexpr int kSchemaVersion = 2;

    // Creates the file when missing. StoreError, without changing the file, when it is not an
    // SQLite database, is corrupt, is another program's database, or has a newer schema.
    explicit RunStore(const std::filesystem::path& file, StoreOptions options = {});
    ~RunStore();
    RunStore(const RunStore&) = delete;
    RunStore& operator=(const RunStore&) = delete;

    const std::filesystem::path& file() const { return m_file; }
    bool readOnly() const { return m_options.readOnly; }
    int schemaVersion() const;

    struct RunHandle {
        std::int64_t id = 0;
        bool resumed = false; // an unfinished run with the same hash was taken up
    };
    // `base` carries the command, experiment, target and space (newRunResult).
    RunHandle beginRun(const RunResult& base, const EvaluationContext& context,
                       const std::string& runHash);
    void finishRun(std::int64_t run, RunStatus status, double wallSeconds,
                   const std::optional<search::Landscape>& landscape = std::nullopt);

    // Every evaluation stored under the context, by candidate.
    std::unordered_map<logic::CanonicalKey, search::CandidateEvaluation, logic::CanonicalKeyHash>
    evaluations(const EvaluationContext& context, const std::vector<std::string>& names) const;
    // Stores a new evaluation (with its learning curve) and records that `run` looked at it.
    void addEvaluation(std::int64_t run, const EvaluationContext& context,
                       const search::CandidateEvaluation& e, const std::vector<std::string>& names);
    // One stored evaluation, read now (another process may have stored it since the run began).
    std::optional<search::CandidateEvaluation>
    evaluation(const EvaluationContext& context, const logic::CanonicalKey& key,
               const std::vector<std::string>& names) const;

    // Claims: before computing a candidate a process claims it for `leaseSeconds`, renews the
    // lease while it computes, and storing the evaluation ends the claim. Stored when the
    // candidate is already stored, Busy while another owner's lease runs; an expired lease is
    // taken over.
    enum class Claim { Claimed, Stored, Busy };
    Claim claim(const EvaluationContext& context, const logic::CanonicalKey& key,
                const std::string& owner, int leaseSeconds);
    void renewClaims(const std::string& owner, int leaseSeconds);
    void releaseClaim(const EvaluationContext& context, const logic::CanonicalKey& key,
                      const std::string& owner);
    void releaseClaims(const std::string& owner);

    // Stores an evaluation made outside any run (the explorer's on-demand evaluations and
    // breakdowns): no run lists it, later runs of the same inputs take it from the store.
    void keepEvaluation(const EvaluationContext& context, const search::CandidateEvaluation& e,
                        const std::vector<std::string>& names);
    // Records that `run` looked at these stored candidates (cache hits), in one transaction.
    void linkEvaluations(std::int64_t run, const EvaluationContext& context,
                         const std::vector<logic::CanonicalKey>& keys);
    // Replaces the stored trace of the run's start `start`: a partial one after each step, the
    // whole one when the start has finished. `traceJson` is traceJson()'s output.
    void saveTrace(std::int64_t run, int start, int steps, bool finished,
                   const std::string& traceJson);

    void saveBreakdown(const EvaluationContext& context, const logic::CanonicalKey& key,
                       const search::StateBreakdown& breakdown);
    std::optional<search::StateBreakdown> breakdown(const EvaluationContext& context,
                                                    const logic::CanonicalKey& key) const;

    std::vector<RunSummary> runs() const;
    // The run as its exporters need it, from the stored rows only. StoreError when there is no
    // such run.
    RunResult loadRun(std::int64_t run) const;

    struct Db; // the SQLite connection; public only so that the .cpp's helpers can name it

private:
    void openReadOnly();
    // StoreError, before anything is written, unless the header and tables are this build's.
    void checkHeader(std::int64_t tables, std::int64_t application, std::int64_t version) const;
    // Inserts (or finds) the evaluation and its curve; the caller holds the lock and a
    // transaction. Returns the row id.
    std::int64_t insertEvaluation(const EvaluationContext& context,
                                  const search::CandidateEvaluation& e,
                                  const std::vector<std::string>& names, const std::string& doing);
    std::filesystem::path m_file;
    StoreOptions m_options;
    std::unique_ptr<Db> m_db;
    mutable std::mutex m_mutex;
};

} // namespace ltlens::store
