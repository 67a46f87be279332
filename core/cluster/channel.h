#pragma once

#include <chrono>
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

// How long a polling loop sleeps when nothing happened. Workers hold a few candidates per thread
// (Coordinator::queuedPerThread), so a reply that waits for the next poll leaves no thread idle;
// polling every 50 or 250 µs measured the same on a full machine.
inline constexpr std::chrono::milliseconds kPollInterval{1};

// Channels for `size` ranks of one process, which pass messages through memory (tests).
std::vector<std::shared_ptr<Channel>> localChannels(int size);

} // namespace ltlens::cluster
