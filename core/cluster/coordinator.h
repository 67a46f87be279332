#pragma once

#include "channel.h"
#include "input_bundle.h"
#include "search/evaluation.h"

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

namespace ltlens::cluster {

// Rank 0's side of a job: sends the inputs to every worker, waits until they are set up, then
// hands candidates to workers with a free thread and collects their evaluations. One thread of
// its own talks to the workers; evaluate() may be called from any number of threads.
class Coordinator {
public:
    // Sends `bundle` to every other rank of `channel`. `names`: the predicates evaluations are
    // written with.
    Coordinator(std::shared_ptr<Channel> channel, const InputBundle& bundle,
                std::vector<std::string> names);
    // Stops talking to the workers; endJob tells them the job is over.
    ~Coordinator();
    Coordinator(const Coordinator&) = delete;
    Coordinator& operator=(const Coordinator&) = delete;

    // Waits until every worker is set up. A worker that cannot work ends the job: InputError (or
    // std::runtime_error for an internal error) with its line, "rank 2: ...".
    void awaitWorkers(std::stop_token stop);
    // Worker threads in all (what the workers reported ready with).
    int workerThreads() const { return m_slots; }
    // Candidates a worker holds per thread: enough that the next one is there when a thread
    // finishes, so that no thread waits a round trip between two candidates (queuedPerThread);
    // no more, so that a batch's last long trainings do not wait behind one busy worker.
    static constexpr int kMaxQueuedPerThread = 3;
    // How many evaluate() calls can keep every worker busy: rank 0's pool threads.
    int capacity() const { return m_slots * kMaxQueuedPerThread; }
    int workers() const { return m_channel->size() - 1; }

    // Evaluates `e` on a worker, waiting for the result. A candidate that fails there throws
    // InputError or std::runtime_error naming the rank and the candidate; Cancelled on `stop`.
    search::CandidateEvaluation evaluate(const logic::Explanation& e, std::stop_token stop);
    // What the workers were sent and have not answered, "rank 2: F(psi_a) & G(!psi_b)", lowest
    // rank first: what they evaluate now, or were evaluating when they died or were stopped.
    std::vector<std::string> inFlight() const;
    // The mean time a candidate spent between the ranks (its round trip less the time it waited
    // for a worker's thread and the time it was evaluated), over the candidates answered so far;
    // 0 before any.
    double overheadSeconds() const;
    int answered() const;

private:
    struct Pending {
        std::string spec;
        std::promise<search::CandidateEvaluation> promise;
        int rank = 0; // 0: not yet sent
        bool abandoned = false;
        std::chrono::steady_clock::time_point sent;
    };
    void talk(std::stop_token stop);
    bool sendQueued();
    void receive(const Message& m);
    void fail(Pending& p, int rank, int kind, const std::string& message);

    std::shared_ptr<Channel> m_channel;
    std::vector<std::string> m_names;
    int m_slots = 0;
    // What each worker thread holds: 1 for candidates that take far longer than a round trip,
    // else 1 + twice the round trips an evaluation lasts, up to kMaxQueuedPerThread; 2 before any
    // is measured. The caller holds the mutex.
    int queuedPerThread() const;

    std::vector<int> m_threads;       // by rank
    std::vector<int> m_sent;          // sent and not yet answered, by rank
    double m_evaluationSeconds = 0.0; // summed over the answered candidates
    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    std::map<std::uint64_t, Pending> m_pending;
    std::deque<std::uint64_t> m_queue;   // not yet sent, oldest first
    std::vector<std::uint64_t> m_cancel; // sent, then abandoned: the worker may stop
    std::uint64_t m_nextId = 1;
    double m_overhead = 0.0; // summed over the answered candidates
    int m_answered = 0;
    std::jthread m_talker;
};

// Tells every other rank of `channel` that the job is over: workers end with `status`.
void endJob(Channel& channel, int status);

} // namespace ltlens::cluster
