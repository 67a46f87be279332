#pragma once

#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

namespace ltlens::cluster {

struct Message {
    int from = 0;
    int tag = 0;
    std::string bytes;
};

// Messages between the ranks of one job: MPI's, or in-process ones for tests. One thread at a
// time uses a channel.
class Channel {
public:
    static constexpr int kAnyRank = -1;
    virtual ~Channel() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;
    virtual void send(int to, int tag, const std::string& bytes) = 0;
    // The next message from `from` (kAnyRank: any rank), or nullopt when none has arrived.
    virtual std::optional<Message> poll(int from) = 0;
};

// The next message from `from`, polling every millisecond: MPI's blocking receive spins a core,
// which an oversubscribed machine cannot spare. Cancelled when `stop` is requested.
Message waitFor(Channel& channel, int from, std::stop_token stop = {});

// Channels for `size` ranks of one process, which pass messages through memory (tests).
std::vector<std::shared_ptr<Channel>> localChannels(int size);

} // namespace ltlens::cluster
