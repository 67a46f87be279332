#include "worker_pool.h"

#include "util/errors.h"

#include <algorithm>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace ltlens::exec {

void JobContext::throwIfStopped() const
{
    if (m_stop.stop_requested())
        throw Cancelled();
}

WorkerPool::WorkerPool(int threads, Priority priority)
{
    const int count = std::max(1, threads);
    m_threads.reserve(static_cast<size_t>(count));
    for (int k = 0; k < count; ++k)
        m_threads.emplace_back([this, priority](std::stop_token st) {
            if (priority == Priority::Background) {
                // Linux schedules threads as tasks, so this lowers only this worker. Failure
                // leaves the normal priority, which is harmless.
                [[maybe_unused]] const int ignored = setpriority(
                    PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kBackgroundNice);
            }
            workerLoop(st);
        });
}

WorkerPool::~WorkerPool()
{
    cancelAll();
    for (auto& t : m_threads)
        t.request_stop();
    m_wake.notify_all();
    // jthread joins on destruction
}

void WorkerPool::enqueue(Item item)
{
    {
        std::lock_guard lock(m_mutex);
        m_queue.push_back(std::move(item));
    }
    m_wake.notify_one();
}

void WorkerPool::workerLoop(std::stop_token poolStop)
{
    while (true) {
        Item item;
        {
            std::unique_lock lock(m_mutex);
            m_wake.wait(lock, poolStop, [this] { return !m_queue.empty(); });
            if (m_queue.empty())
                return; // pool stopping
            item = std::move(m_queue.front());
            m_queue.pop_front();
            ++m_busy;
            m_running.push_back(item.stop);
        }
        item.run(item.stop->stop_requested());
        {
            std::lock_guard lock(m_mutex);
            --m_busy;
            std::erase(m_running, item.stop);
        }
        m_idle.notify_all();
    }
}

void WorkerPool::cancelAll()
{
    std::deque<Item> dropped;
    {
        std::lock_guard lock(m_mutex);
        for (auto& s : m_running)
            s->request_stop();
        dropped.swap(m_queue);
    }
    // Complete the dropped jobs' futures with Cancelled, outside the lock.
    for (auto& item : dropped) {
        item.stop->request_stop();
        item.run(true);
    }
    m_idle.notify_all();
}

void WorkerPool::waitIdle()
{
    std::unique_lock lock(m_mutex);
    m_idle.wait(lock, [this] { return m_queue.empty() && m_busy == 0; });
}

int WorkerPool::pendingJobs() const
{
    std::lock_guard lock(m_mutex);
    return static_cast<int>(m_queue.size()) + m_busy;
}

} // namespace ltlens::exec
