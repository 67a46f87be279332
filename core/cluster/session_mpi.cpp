// The session of a build with MPI (OpenMPI's mpirun, Slurm's srun).
#include "coordinator.h"
#include "session.h"

#include <cstdint>
#include <cstdlib>
#include <stdexcept>

#include <mpi.h>

namespace ltlens::cluster {

namespace {

// MPI's byte messages. Every call comes from one thread at a time (MPI_THREAD_SERIALIZED).
class MpiChannel final : public Channel {
public:
    MpiChannel()
    {
        MPI_Comm_rank(MPI_COMM_WORLD, &m_rank);
        MPI_Comm_size(MPI_COMM_WORLD, &m_size);
    }
    int rank() const override { return m_rank; }
    int size() const override { return m_size; }
    void send(int to, int tag, const std::string& bytes) override
    {
        if (bytes.size() > static_cast<size_t>(INT32_MAX))
            throw std::runtime_error("a message of more than 2 GiB for rank " + std::to_string(to));
        MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
    }
    std::optional<Message> poll(int from) override
    {
        int arrived = 0;
        MPI_Status status;
        MPI_Iprobe(from == kAnyRank ? MPI_ANY_SOURCE : from, MPI_ANY_TAG, MPI_COMM_WORLD, &arrived,
                   &status);
        if (!arrived)
            return std::nullopt;
        int count = 0;
        MPI_Get_count(&status, MPI_BYTE, &count);
        Message m;
        m.from = status.MPI_SOURCE;
        m.tag = status.MPI_TAG;
        m.bytes.resize(static_cast<size_t>(count));
        MPI_Recv(m.bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        return m;
    }

private:
    int m_rank = 0;
    int m_size = 1;
};

struct State {
    bool started = false;
    bool released = false;
    std::shared_ptr<Channel> channel;
};

State& state()
{
    static State s;
    return s;
}

// Whether a launcher started this process as a rank: mpirun (OpenMPI), or srun and other PMI
// launchers. A plain start never initialises MPI, which would take a while and may start
// helper daemons.
bool launchedAsRank()
{
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
        if (std::getenv(name))
            return true;
    return false;
}

} // namespace

void startSession(int& argc, char**& argv)
{
    if (!launchedAsRank())
        return;
    int provided = MPI_THREAD_SINGLE;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
    if (provided < MPI_THREAD_SERIALIZED) {
        MPI_Finalize();
        throw std::runtime_error("this MPI library cannot be called from several threads");
    }
    state().started = true;
    auto channel = std::make_shared<MpiChannel>();
    if (channel->size() > 1)
        state().channel = std::move(channel);
}

bool mpiBuilt()
{
    return true;
}

int sessionRank()
{
    return state().channel ? state().channel->rank() : 0;
}

int sessionSize()
{
    return state().channel ? state().channel->size() : 1;
}

std::shared_ptr<Channel> sessionChannel()
{
    return state().channel;
}

void releaseWorkers(int status)
{
    auto& s = state();
    if (s.channel && s.channel->rank() == 0 && !s.released)
        endJob(*s.channel, status);
    s.released = true;
}

void endSession(int status)
{
    auto& s = state();
    if (!s.started)
        return;
    releaseWorkers(status);
    s.channel.reset();
    MPI_Finalize();
    s.started = false;
}

} // namespace ltlens::cluster
