#pragma once

#include "experiment/experiment.h"
#include "run_common.h"
#include "search/evaluation.h"
#include "search/run_setup.h"

#include <memory>
#include <string>
#include <vector>

namespace ltlens::cluster {
class Coordinator;
class RemoteEvaluator;
} // namespace ltlens::cluster

namespace ltlens::cli {

// Whether this process is a worker rank of an MPI job (rank 1 and up).
bool isWorkerRank();
// A worker's part in search, exhaustive and landscape: the same options as rank 0 (mpirun gives
// every rank the same arguments), the files from rank 0. Returns 0 once rank 0 ends the job:
// rank 0's status is the job's.
int serveAsWorker(const RunOptions& options, const std::vector<std::string>& extra);
// A worker's part in any other command: wait until rank 0 is done (0).
int waitForRankZero();

// Rank 0's side of search, exhaustive and landscape. In a job of one it changes nothing.
class Distribution {
public:
    // Sends the inputs to the workers, which set up while rank 0 does.
    Distribution(const Experiment& experiment, const RunOptions& options);
    ~Distribution();
    Distribution(const Distribution&) = delete;
    Distribution& operator=(const Distribution&) = delete;

    bool active() const { return m_coordinator != nullptr; }
    // Waits for the workers (InputError naming a rank that cannot work) and wraps `local`.
    void start(const search::RunSetup& setup);
    // What the run evaluates with: the workers, or `local`.
    const search::Evaluator& evaluator(const search::Evaluator& local) const;
    // The threads the run works with: the workers' threads, or `local`.
    int threads(int local) const;
    // The threads of rank 0's pool: enough waiting calls to keep every worker thread busy
    // (Coordinator::capacity), or `local`.
    int poolThreads(int local) const;
    int workers() const;
    // "between ranks: 877 candidates, 0.31 ms each (round trip less the evaluation); 531 exact
    // twins copied on rank 0", or empty in a job of one.
    std::string overheadText() const;
    // " (unanswered: rank 1: F(psi_g) & G(!psi_o))": what a worker that died or was stopped was
    // evaluating; empty when nothing is unanswered.
    std::string unansweredText() const;

private:
    std::unique_ptr<cluster::Coordinator> m_coordinator;
    std::unique_ptr<cluster::RemoteEvaluator> m_remote;
};

} // namespace ltlens::cli
