#include "worker.h"

#include "exec/worker_pool.h"
#include "logic/parser.h"
#include "protocol.h"
#include "util/errors.h"

#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

namespace ltlens::cluster {

using nlohmann::json;

namespace {

json failure(FailureKind kind, const std::string& message)
{
    return {{"kind", static_cast<int>(kind)}, {"message", message}};
}

// The answer to one candidate: its evaluation, or why there is none.
std::pair<int, json> answerFor(const WorkerSetup& setup, const std::string& spec,
                               std::stop_token stop)
{
    try {
        const auto e = logic::parseExplanation(spec, setup.predicates);
        return {kResult,
                {{"evaluation",
                  evaluationToWire(setup.evaluator->evaluate(e, stop), setup.predicates.names())}}};
    } catch (const Cancelled&) {
        return {kFailed, failure(FailureKind::Cancelled, "stopped")};
    } catch (const InputError& e) {
        return {kFailed, failure(FailureKind::Input, e.what())};
    } catch (const logic::ParseError& e) {
        return {kFailed, failure(FailureKind::Input, e.what())};
    } catch (const std::exception& e) {
        return {kFailed, failure(FailureKind::Internal, e.what())};
    }
}

// The candidates of one worker: taken from rank 0, evaluated on the pool, answered in the order
// they finish.
class Server {
public:
    Server(Channel& channel, const WorkerSetup& setup)
        : m_channel(channel)
        , m_setup(setup)
        , m_pool(setup.threads)
    {}

    // Until rank 0 ends the job: its status.
    int run(std::stop_token stop)
    {
        for (;;) {
            if (stop.stop_requested())
                throw Cancelled();
            bool busy = false;
            while (auto m = m_channel.poll(0)) {
                busy = true;
                if (m->tag == kQuit) {
                    m_pool.cancelAll();
                    return decode(m->bytes, "rank 0's message").value("status", 0);
                }
                take(*m);
            }
            busy = answerFinished() || busy;
            if (!busy)
                std::this_thread::sleep_for(kPollInterval);
        }
    }

private:
    void take(const Message& m)
    {
        const json j = decode(m.bytes, "rank 0's message");
        const auto id = j.at("id").get<std::uint64_t>();
        if (m.tag == kCancel) {
            if (const auto it = m_jobs.find(id); it != m_jobs.end())
                it->second.cancel();
            return;
        }
        if (m.tag != kRequest)
            return;
        const std::string spec = j.at("spec").get<std::string>();
        const auto taken = std::chrono::steady_clock::now();
        m_jobs[id] = m_pool.submit([this, id, spec, taken](const exec::JobContext& ctx) {
            const std::chrono::duration<double> queued = std::chrono::steady_clock::now() - taken;
            auto [tag, answer] = answerFor(m_setup, spec, ctx.stopToken());
            answer["id"] = id;
            answer["queued_seconds"] = queued.count(); // waited for a thread: not the trip's cost
            std::lock_guard lock(m_mutex);
            m_finished.emplace_back(tag, encode(answer), id);
        });
    }

    bool answerFinished()
    {
        std::deque<std::tuple<int, std::string, std::uint64_t>> finished;
        {
            std::lock_guard lock(m_mutex);
            finished.swap(m_finished);
        }
        for (const auto& [tag, bytes, id] : finished) {
            m_jobs.erase(id);
            m_channel.send(0, tag, bytes);
        }
        return !finished.empty();
    }

    Channel& m_channel;
    const WorkerSetup& m_setup;
    std::map<std::uint64_t, exec::JobHandle<void>> m_jobs;
    std::mutex m_mutex;
    std::deque<std::tuple<int, std::string, std::uint64_t>> m_finished;
    exec::WorkerPool m_pool; // last: joined before the members its jobs use go
};

// The worker's evaluator, or the one line (and status) that says why it has none.
std::optional<json> setUp(const InputBundle& bundle, const BuildWorker& build, WorkerSetup& setup)
{
    if (bundle.program != programIdentity())
        return json{{"status", 2},
                    {"message", "its program differs from rank 0's (" + programIdentity() +
                                    " against " + bundle.program + ")"}};
    try {
        setup = build(bundle);
        if (const auto differs = compareInputs(bundle.files, setup.inputs); !differs.empty())
            return json{{"status", 2}, {"message", differs}};
    } catch (const Cancelled&) {
        throw;
    } catch (const InputError& e) {
        return json{{"status", 2}, {"message", e.what()}};
    } catch (const logic::ParseError& e) {
        return json{{"status", 2}, {"message", std::string("formula: ") + e.what()}};
    } catch (const std::exception& e) {
        return json{{"status", 1}, {"message", std::string("internal error: ") + e.what()}};
    }
    return std::nullopt;
}

} // namespace

int awaitJobEnd(Channel& channel, std::stop_token stop)
{
    for (;;) {
        const Message m = waitFor(channel, 0, stop);
        if (m.tag == kQuit)
            return decode(m.bytes, "rank 0's message").value("status", 0);
    }
}

int serveCandidates(Channel& channel, const BuildWorker& build, std::stop_token stop)
{
    const Message first = waitFor(channel, 0, stop);
    if (first.tag == kQuit)
        return decode(first.bytes, "rank 0's message").value("status", 0);
    WorkerSetup setup;
    std::optional<json> failed;
    try {
        failed = setUp(bundleFromJson(decode(first.bytes, "rank 0's inputs")), build, setup);
    } catch (const InputError& e) {
        failed = json{{"status", 2}, {"message", e.what()}};
    }
    if (failed) {
        channel.send(0, kSetupFailed, encode(*failed));
        return awaitJobEnd(channel, stop);
    }
    channel.send(0, kReady, encode(json{{"threads", setup.threads}}));
    Server server(channel, setup);
    return server.run(stop);
}

} // namespace ltlens::cluster
