#include "coordinator.h"

#include "logic/printers.h"
#include "protocol.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace ltlens::cluster {

using nlohmann::json;
using namespace std::chrono_literals;

Coordinator::Coordinator(std::shared_ptr<Channel> channel, const InputBundle& bundle,
                         std::vector<std::string> names)
    : m_channel(std::move(channel))
    , m_names(std::move(names))
    , m_threads(static_cast<size_t>(m_channel->size()), 0)
    , m_sent(static_cast<size_t>(m_channel->size()), 0)
{
    const std::string bytes = encode(toJson(bundle));
    for (int r = 1; r < m_channel->size(); ++r)
        m_channel->send(r, kInputs, bytes);
}

Coordinator::~Coordinator()
{
    if (m_talker.joinable()) {
        m_talker.request_stop();
        m_talker.join();
    }
}

void Coordinator::awaitWorkers(std::stop_token stop)
{
    for (int waiting = workers(); waiting > 0; --waiting) {
        const Message m = waitFor(*m_channel, Channel::kAnyRank, stop);
        const json j = decode(m.bytes, "rank " + std::to_string(m.from) + "'s answer");
        const std::string who = "rank " + std::to_string(m.from) + ": ";
        if (m.tag == kSetupFailed) {
            const auto line = who + j.value("message", std::string("could not set up"));
            if (j.value("status", 2) == 2)
                throw InputError(line);
            throw std::runtime_error(line);
        }
        if (m.tag != kReady)
            throw std::runtime_error(who + "answered out of turn (message " +
                                     std::to_string(m.tag) + ")");
        const int threads = std::max(1, j.value("threads", 1));
        m_threads[static_cast<size_t>(m.from)] = threads;
        m_slots += threads;
    }
    m_talker = std::jthread([this](std::stop_token st) { talk(st); });
}

search::CandidateEvaluation Coordinator::evaluate(const logic::Explanation& e, std::stop_token stop)
{
    std::future<search::CandidateEvaluation> result;
    std::uint64_t id = 0;
    {
        std::lock_guard lock(m_mutex);
        id = m_nextId++;
        auto& p = m_pending[id];
        p.spec = logic::toReference(logic::canonicalize(e), m_names);
        result = p.promise.get_future();
        m_queue.push_back(id);
    }
    m_wake.notify_one();
    while (result.wait_for(20ms) != std::future_status::ready) {
        if (!stop.stop_requested())
            continue;
        std::lock_guard lock(m_mutex);
        const auto it = m_pending.find(id);
        if (it == m_pending.end())
            break; // answered meanwhile
        if (it->second.rank == 0) {
            m_queue.erase(std::find(m_queue.begin(), m_queue.end(), id));
            m_pending.erase(it);
        } else {
            it->second.abandoned = true;
            m_cancel.push_back(id);
        }
        throw Cancelled();
    }
    return result.get();
}

std::vector<std::string> Coordinator::inFlight() const
{
    std::vector<std::pair<int, std::string>> running;
    {
        std::lock_guard lock(m_mutex);
        for (const auto& [id, p] : m_pending)
            if (p.rank > 0)
                running.emplace_back(p.rank, p.spec);
    }
    std::sort(running.begin(), running.end());
    std::vector<std::string> out;
    for (const auto& [rank, spec] : running)
        out.push_back("rank " + std::to_string(rank) + ": " + spec);
    return out;
}

int Coordinator::queuedPerThread() const
{
    if (m_answered == 0 || m_evaluationSeconds <= 0.0)
        return 2;
    // Round trips per evaluation: a training of minutes needs nothing queued behind it, exact
    // candidates of milliseconds need twice their round trips queued (their times vary).
    const double trips = m_overhead / m_evaluationSeconds;
    if (trips < 0.01)
        return 1;
    return std::clamp(1 + static_cast<int>(std::ceil(2.0 * trips)), 1, kMaxQueuedPerThread);
}

double Coordinator::overheadSeconds() const
{
    std::lock_guard lock(m_mutex);
    return m_answered > 0 ? m_overhead / m_answered : 0.0;
}

int Coordinator::answered() const
{
    std::lock_guard lock(m_mutex);
    return m_answered;
}

void Coordinator::talk(std::stop_token stop)
{
    while (!stop.stop_requested()) {
        bool busy = sendQueued();
        while (auto m = m_channel->poll(Channel::kAnyRank)) {
            receive(*m);
            busy = true;
        }
        if (!busy) {
            std::unique_lock lock(m_mutex);
            m_wake.wait_for(lock, kPollInterval);
        }
    }
}

bool Coordinator::sendQueued()
{
    std::vector<std::tuple<int, int, std::string>> out; // rank, tag, bytes
    {
        std::lock_guard lock(m_mutex);
        for (const auto id : m_cancel)
            if (const auto it = m_pending.find(id); it != m_pending.end())
                out.emplace_back(it->second.rank, kCancel, encode(json{{"id", id}}));
        m_cancel.clear();
        const int depth = queuedPerThread();
        while (!m_queue.empty()) {
            // The rank with the most room for another candidate, the lowest of equals.
            int rank = 0;
            int room = 0;
            for (size_t r = 1; r < m_threads.size(); ++r)
                if (const int free = m_threads[r] * depth - m_sent[r]; free > room) {
                    room = free;
                    rank = static_cast<int>(r);
                }
            if (room == 0)
                break;
            ++m_sent[static_cast<size_t>(rank)];
            const auto id = m_queue.front();
            m_queue.pop_front();
            auto& p = m_pending.at(id);
            p.rank = rank;
            p.sent = std::chrono::steady_clock::now();
            out.emplace_back(rank, kRequest, encode(json{{"id", id}, {"spec", p.spec}}));
        }
    }
    for (const auto& [rank, tag, bytes] : out)
        m_channel->send(rank, tag, bytes);
    return !out.empty();
}

void Coordinator::receive(const Message& m)
{
    if (m.tag != kResult && m.tag != kFailed)
        return;
    const json j = decode(m.bytes, "rank " + std::to_string(m.from) + "'s answer");
    std::lock_guard lock(m_mutex);
    const auto it = m_pending.find(j.at("id").get<std::uint64_t>());
    if (it == m_pending.end())
        return;
    --m_sent[static_cast<size_t>(m.from)];
    Pending& p = it->second;
    if (!p.abandoned) {
        if (m.tag == kFailed) {
            fail(p, m.from, j.value("kind", 1), j.value("message", std::string()));
        } else {
            try {
                auto e = evaluationFromWire(j.at("evaluation"), m_names);
                const std::chrono::duration<double> trip =
                    std::chrono::steady_clock::now() - p.sent;
                m_overhead +=
                    std::max(0.0, trip.count() - e.seconds - j.value("queued_seconds", 0.0));
                m_evaluationSeconds += e.seconds;
                ++m_answered;
                p.promise.set_value(std::move(e));
            } catch (const std::exception& e) {
                fail(p, m.from, static_cast<int>(FailureKind::Internal),
                     std::string("an evaluation that does not read back: ") + e.what());
            }
        }
    }
    m_pending.erase(it);
}

void Coordinator::fail(Pending& p, int rank, int kind, const std::string& message)
{
    const std::string line =
        "rank " + std::to_string(rank) + ", candidate " + p.spec + ": " + message;
    if (kind == static_cast<int>(FailureKind::Cancelled))
        p.promise.set_exception(std::make_exception_ptr(Cancelled()));
    else if (kind == static_cast<int>(FailureKind::Input))
        p.promise.set_exception(std::make_exception_ptr(InputError(line)));
    else
        p.promise.set_exception(std::make_exception_ptr(std::runtime_error(line)));
}

void endJob(Channel& channel, int status)
{
    const std::string bytes = encode(json{{"status", status}});
    for (int r = 1; r < channel.size(); ++r)
        channel.send(r, kQuit, bytes);
}

} // namespace ltlens::cluster
