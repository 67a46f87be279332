#pragma once

// One ltlens-pyhost process and the socket to it. Requests are answered in order; a mutex makes a
// host safe to share, but each worker thread gets its own (python_environment.cpp), so that
// threads never wait for each other's Python.

#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

namespace ltlens::env::python {

struct StepReply {
    std::uint8_t flags = 0;
    double reward = 0.0;
};

class HostProcess {
public:
    // Starts the host and has it import the module and describe the class (`configJson`, see
    // PythonHost::configure). `label` ("module.Class") names it in errors. Throws
    // UserCodeError for the user's code, InputError when the host cannot start.
    HostProcess(const std::string& configJson, std::string label);
    ~HostProcess();
    HostProcess(const HostProcess&) = delete;
    HostProcess& operator=(const HostProcess&) = delete;

    // The class's description, as JSON text.
    const std::string& description() const { return m_description; }

    std::uint32_t create();
    void reset(std::uint32_t id, std::uint64_t seed, std::vector<float>& obs,
               std::vector<double>& features);
    StepReply step(std::uint32_t id, std::span<const float> action, std::vector<float>& obs,
                   std::vector<double>& features);
    // The scene as JSON text (empty without render_scene), and the caption (empty without one).
    std::pair<std::string, std::string> scene(std::uint32_t id);
    // The caption alone (empty without one): the states table asks for many, the scene for one.
    std::string caption(std::uint32_t id);
    // Never throws: called from destructors.
    void close(std::uint32_t id) noexcept;

private:
    std::string call(const std::string& request);
    void shutdown() noexcept;
    [[noreturn]] void hostGone(const std::string& why);

    std::mutex m_mutex;
    std::string m_label;
    int m_fd = -1;
    pid_t m_pid = -1;
    std::string m_description;
};

// The host program: $LTLENS_PYHOST, else PREFIX/lib/ltlens/ltlens-pyhost of an installed ltlens,
// else the one of the build tree. InputError when none exists.
std::string hostProgram();

} // namespace ltlens::env::python
