#pragma once

#include "util/errors.h"

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <stop_token>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

namespace ltlens::exec {

// What a running job sees: its stop token (checked cooperatively) and a progress sink.
class JobContext {
public:
    JobContext(std::stop_token stop, std::function<void(double)> progress)
        : m_stop(std::move(stop))
        , m_progress(std::move(progress))
    {}
    bool stopRequested() const { return m_stop.stop_requested(); }
    const std::stop_token& stopToken() const { return m_stop; }
    // Throws ltlens::Cancelled when a stop was requested: call it at safe points.
    void throwIfStopped() const;
    // fraction in [0, 1]
    void reportProgress(double fraction) const
    {
        if (m_progress)
            m_progress(fraction);
    }

private:
    std::stop_token m_stop;
    std::function<void(double)> m_progress;
};

// A handle on one submitted job: cancel it, wait for it, read its result.
template <typename R>
class JobHandle {
public:
    JobHandle() = default;
    JobHandle(std::shared_future<R> future, std::shared_ptr<std::stop_source> stop)
        : m_future(std::move(future))
        , m_stop(std::move(stop))
    {}
    void cancel()
    {
        if (m_stop)
            m_stop->request_stop();
    }
    // Rethrows the job's exception; ltlens::Cancelled when it was cancelled.
    decltype(auto) get() const { return m_future.get(); }
    void wait() const { m_future.wait(); }
    bool ready() const
    {
        return m_future.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
    }

private:
    std::shared_future<R> m_future;
    std::shared_ptr<std::stop_source> m_stop;
};

// Fixed set of std::jthreads that run jobs side by side, first in first out. Each job has its
// own stop source; cancelAll() stops every queued and running job. Jobs cancelled before they
// start never run and report ltlens::Cancelled. The destructor cancels what is left and joins.
class WorkerPool {
public:
    // Background workers run at a lower scheduling priority (nice +10) so that an interactive
    // thread, the GUI's, is served first on a busy machine. Results do not depend on it.
    enum class Priority { Normal, Background };
    static constexpr int kBackgroundNice = 10;

    explicit WorkerPool(int threads, Priority priority = Priority::Normal);
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    int threadCount() const { return static_cast<int>(m_threads.size()); }

    // fn(const JobContext&) -> R. progress, when given, is called from the worker thread.
    template <typename Fn, typename R = std::invoke_result_t<Fn, const JobContext&>>
    JobHandle<R> submit(Fn fn, std::function<void(double)> progress = {})
    {
        auto stop = std::make_shared<std::stop_source>();
        auto promise = std::make_shared<std::promise<R>>();
        auto body = std::make_shared<Fn>(std::move(fn));
        JobHandle<R> handle(promise->get_future().share(), stop);
        enqueue(Item{stop, [promise, body, stop, progress = std::move(progress)](bool cancelled) {
                         if (cancelled) {
                             promise->set_exception(std::make_exception_ptr(Cancelled()));
                             return;
                         }
                         try {
                             JobContext ctx(stop->get_token(), progress);
                             if constexpr (std::is_void_v<R>) {
                                 (*body)(ctx);
                                 promise->set_value();
                             } else {
                                 promise->set_value((*body)(ctx));
                             }
                         } catch (...) {
                             promise->set_exception(std::current_exception());
                         }
                     }});
        return handle;
    }

    // Stops every queued and running job.
    void cancelAll();
    // Blocks until the queue is empty and no job runs.
    void waitIdle();
    int pendingJobs() const;

private:
    struct Item {
        std::shared_ptr<std::stop_source> stop;
        std::function<void(bool cancelled)> run;
    };
    void enqueue(Item item);
    void workerLoop(std::stop_token poolStop);

    mutable std::mutex m_mutex;
    std::condition_variable_any m_wake;
    std::condition_variable m_idle;
    std::deque<Item> m_queue;
    std::vector<std::shared_ptr<std::stop_source>> m_running;
    int m_busy = 0;
    std::vector<std::jthread> m_threads;
};

// Runs fn(input, ctx) for every input on the pool and returns the results in input order, so
// the outcome never depends on the thread count. The first exception is rethrown after all jobs
// have finished.
template <typename In, typename Fn>
auto parallelMap(WorkerPool& pool, const std::vector<In>& inputs, Fn fn)
    -> std::vector<std::invoke_result_t<Fn, const In&, const JobContext&>>
{
    using R = std::invoke_result_t<Fn, const In&, const JobContext&>;
    std::vector<JobHandle<R>> handles;
    handles.reserve(inputs.size());
    for (const auto& in : inputs)
        handles.push_back(pool.submit([&in, &fn](const JobContext& ctx) { return fn(in, ctx); }));
    std::exception_ptr first;
    std::vector<R> out;
    out.reserve(inputs.size());
    for (auto& h : handles) {
        h.wait();
        try {
            out.push_back(h.get());
        } catch (...) {
            if (!first)
                first = std::current_exception();
        }
    }
    if (first)
        std::rethrow_exception(first);
    return out;
}

} // namespace ltlens::exec
