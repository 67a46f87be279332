#include "host_pool.h"

#include "util/errors.h"

namespace ltlens::env::python {

namespace {

// Idle hosts kept for threads to come (each holds an interpreter, tens of MB).
size_t maxIdle()
{
    return std::max(2u, std::thread::hardware_concurrency()) + 1;
}

} // namespace

HostPool::HostPool(std::string config, std::string label, std::unique_ptr<HostProcess> first)
    : m_config(std::move(config))
    , m_label(std::move(label))
    , m_description(first->description())
{
    m_idle.push_back(std::move(first));
}

std::shared_ptr<HostProcess> HostPool::acquire()
{
    const auto self = std::this_thread::get_id();
    std::unique_ptr<HostProcess> host;
    {
        const std::lock_guard lock(m_mutex);
        if (auto it = m_byThread.find(self); it != m_byThread.end())
            if (auto alive = it->second.lock())
                return alive;
        if (!m_idle.empty()) {
            host = std::move(m_idle.back());
            m_idle.pop_back();
        }
    }
    if (!host) {
        // Started outside the lock: importing the module takes a while, and other threads
        // need not wait for it.
        host = std::make_unique<HostProcess>(m_config, m_label);
        if (host->description() != m_description)
            throw InputError(m_label + ": the class describes itself differently than when the "
                                       "experiment was read (was the module changed?)");
    }
    auto leased = lease(std::move(host));
    const std::lock_guard lock(m_mutex);
    m_byThread[self] = leased;
    return leased;
}

std::shared_ptr<HostProcess> HostPool::lease(std::unique_ptr<HostProcess> host)
{
    std::weak_ptr<HostPool> pool = weak_from_this();
    return std::shared_ptr<HostProcess>(host.release(), [pool](HostProcess* p) {
        if (auto alive = pool.lock())
            alive->giveBack(p);
        else
            delete p;
    });
}

void HostPool::giveBack(HostProcess* host)
{
    std::unique_ptr<HostProcess> owned(host);
    const std::lock_guard lock(m_mutex);
    std::erase_if(m_byThread, [](const auto& entry) { return entry.second.expired(); });
    if (m_idle.size() < maxIdle())
        m_idle.push_back(std::move(owned));
}

} // namespace ltlens::env::python
