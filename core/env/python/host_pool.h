#pragma once

// The hosts of one Python environment: each thread that makes simulators gets a host of its own,
// so that worker threads step their Python side by side, each under its own GIL. A host whose
// last simulator is gone waits, idle, for the next thread.

#include "env/python/host_process.h"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace ltlens::env::python {

class HostPool : public std::enable_shared_from_this<HostPool> {
public:
    // `first` already described the class; every later host must describe it the same way.
    HostPool(std::string config, std::string label, std::unique_ptr<HostProcess> first);

    // The calling thread's host, started when it has none.
    std::shared_ptr<HostProcess> acquire();

private:
    void giveBack(HostProcess* host);
    std::shared_ptr<HostProcess> lease(std::unique_ptr<HostProcess> host);

    std::string m_config;
    std::string m_label;
    std::string m_description;
    std::mutex m_mutex;
    std::map<std::thread::id, std::weak_ptr<HostProcess>> m_byThread;
    std::vector<std::unique_ptr<HostProcess>> m_idle;
};

} // namespace ltlens::env::python
