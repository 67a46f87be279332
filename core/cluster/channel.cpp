#include "channel.h"

#include "util/errors.h"

#include <chrono>
#include <deque>
#include <mutex>
#include <thread>

namespace ltlens::cluster {

Message waitFor(Channel& channel, int from, std::stop_token stop)
{
    for (;;) {
        if (auto m = channel.poll(from))
            return std::move(*m);
        if (stop.stop_requested())
            throw Cancelled();
        std::this_thread::sleep_for(kPollInterval);
    }
}

namespace {

// Every rank's inbox, in arrival order.
struct Hub {
    std::mutex mutex;
    std::vector<std::deque<Message>> inbox;
};

class LocalChannel final : public Channel {
public:
    LocalChannel(std::shared_ptr<Hub> hub, int rank)
        : m_hub(std::move(hub))
        , m_rank(rank)
    {}
    int rank() const override { return m_rank; }
    int size() const override { return static_cast<int>(m_hub->inbox.size()); }
    void send(int to, int tag, const std::string& bytes) override
    {
        std::lock_guard lock(m_hub->mutex);
        m_hub->inbox.at(static_cast<size_t>(to)).push_back({m_rank, tag, bytes});
    }
    std::optional<Message> poll(int from) override
    {
        std::lock_guard lock(m_hub->mutex);
        auto& box = m_hub->inbox[static_cast<size_t>(m_rank)];
        for (auto it = box.begin(); it != box.end(); ++it)
            if (from == kAnyRank || it->from == from) {
                Message m = std::move(*it);
                box.erase(it);
                return m;
            }
        return std::nullopt;
    }

private:
    std::shared_ptr<Hub> m_hub;
    int m_rank;
};

} // namespace

std::vector<std::shared_ptr<Channel>> localChannels(int size)
{
    auto hub = std::make_shared<Hub>();
    hub->inbox.resize(static_cast<size_t>(size));
    std::vector<std::shared_ptr<Channel>> out;
    for (int r = 0; r < size; ++r)
        out.push_back(std::make_shared<LocalChannel>(hub, r));
    return out;
}

} // namespace ltlens::cluster
