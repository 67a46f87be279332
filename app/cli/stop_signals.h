#pragma once

#include <stop_token>

namespace ltlens::cli {

// SIGINT and SIGTERM become a stop request instead of killing the process: the running search
// cancels its jobs, the store stays consistent and the command exits with 128 + the signal.
// A second signal ends the process at once. Install before any thread starts: the signals are
// blocked in every thread and received by one watcher thread.
void installStopSignals();
std::stop_token stopToken();
// No "stopping" line from now on: a worker rank of an MPI job (rank 0 speaks for the job), or a
// rank 0 that has said its last line and only waits for the launcher to end the job.
void quietStopMessages();
// The signal that asked to stop, 0 when none did.
int stopSignal();

} // namespace ltlens::cli
