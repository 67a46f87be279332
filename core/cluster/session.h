#pragma once

#include "channel.h"

#include <memory>

namespace ltlens::cluster {

// The MPI job this process is a rank of. Without MPI in the build, or when the process was not
// started by mpirun or srun (their environment says so), it is a job of one rank and nothing
// changes.
//
// Starts MPI when a launcher started the process. First thing in main, before any thread.
void startSession(int& argc, char**& argv);
bool mpiBuilt();
int sessionRank();
int sessionSize();
// The ranks' channel; null in a job of one.
std::shared_ptr<Channel> sessionChannel();
// Ends the job: on rank 0 it first tells the workers (endJob) with `status`, unless
// releaseWorkers did; then MPI ends. Last thing in main.
void endSession(int status);
// Rank 0: tells the workers now that the job is over (a command that needs none of them).
void releaseWorkers(int status);

} // namespace ltlens::cluster
