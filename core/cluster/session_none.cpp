// The session of a build without MPI: always a job of one.
#include "session.h"

namespace ltlens::cluster {

void startSession(int&, char**&) {}
bool mpiBuilt()
{
    return false;
}
int sessionRank()
{
    return 0;
}
int sessionSize()
{
    return 1;
}
std::shared_ptr<Channel> sessionChannel()
{
    return nullptr;
}
void endSession(int) {}
void releaseWorkers(int) {}

} // namespace ltlens::cluster
