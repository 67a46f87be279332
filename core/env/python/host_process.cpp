#include "host_process.h"

#include "env/python/wire.h"
#include "util/errors.h"
#include "util/install_paths.h"
#include "util/user_code_log.h"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <thread>

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#ifndef LTLENS_BUILD_PYHOST
#define LTLENS_BUILD_PYHOST ""
#endif

extern char** environ;

namespace ltlens::env::python {

namespace fs = std::filesystem;

namespace {

// The fd the host finds its socket on.
constexpr int kHostFd = 3;

bool isExecutable(const fs::path& p)
{
    return !p.empty() && ::access(p.c_str(), X_OK) == 0;
}

std::string exitDescription(int status)
{
    if (WIFSIGNALED(status))
        return std::string("was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
               strsignal(WTERMSIG(status)) + ")";
    if (WIFEXITED(status))
        return "exited with status " + std::to_string(WEXITSTATUS(status));
    return "stopped";
}

} // namespace

std::string hostProgram()
{
    if (const char* given = std::getenv("LTLENS_PYHOST"); given && *given) {
        if (!isExecutable(given))
            throw InputError(std::string("LTLENS_PYHOST: ") + given + " is not an executable");
        return given;
    }
    const fs::path dir = programDirectory();
    for (const fs::path& candidate :
         {dir.filename() == "bin" ? dir.parent_path() / "lib" / "ltlens" / "ltlens-pyhost"
                                  : fs::path(),
          fs::path(LTLENS_BUILD_PYHOST)})
        if (isExecutable(candidate))
            return candidate.string();
    throw InputError("ltlens-pyhost not found: this ltlens was installed without Python "
                     "environments (set LTLENS_PYHOST to the host program)");
}

HostProcess::HostProcess(const std::string& configJson, std::string label)
    : m_label(std::move(label))
{
    const std::string program = hostProgram();
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
        throw InputError(
            m_label + ": cannot start the Python host (socketpair: " + std::strerror(errno) + ")");
    // dup2 onto itself would keep close-on-exec: move the child's end above kHostFd first.
    if (sv[1] <= kHostFd) {
        const int moved = ::fcntl(sv[1], F_DUPFD_CLOEXEC, kHostFd + 1);
        ::close(sv[1]);
        sv[1] = moved;
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, 2, 1); // the user's print() goes to stderr
    posix_spawn_file_actions_adddup2(&actions, sv[1], kHostFd);
    const std::string fdText = std::to_string(kHostFd);
    std::vector<char*> argv{const_cast<char*>(program.c_str()), const_cast<char*>("--fd"),
                            const_cast<char*>(fdText.c_str()), nullptr};
    const int rc = ::posix_spawn(&m_pid, program.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(sv[1]);
    if (rc != 0) {
        ::close(sv[0]);
        throw InputError(m_label + ": cannot start " + program + " (" + std::strerror(rc) + ")");
    }
    m_fd = sv[0];
    try {
        Writer w;
        w.u8(static_cast<std::uint8_t>(Op::Describe)).text(configJson);
        const std::string reply = call(w.bytes());
        Reader r(reply);
        m_description = r.text();
    } catch (...) {
        shutdown();
        throw;
    }
}

HostProcess::~HostProcess()
{
    shutdown();
}

void HostProcess::shutdown() noexcept
{
    if (m_fd >= 0)
        ::close(m_fd);
    m_fd = -1;
    if (m_pid <= 0)
        return;
    // The host leaves when its socket closes; one stuck in the user's code is killed.
    int status = 0;
    for (int k = 0; k < 200; ++k) {
        const pid_t done = ::waitpid(m_pid, &status, WNOHANG);
        if (done == m_pid || (done < 0 && errno != EINTR)) {
            m_pid = -1;
            return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(m_pid, SIGKILL);
    ::waitpid(m_pid, &status, 0);
    m_pid = -1;
}

void HostProcess::hostGone(const std::string& why)
{
    std::string how = "closed its connection";
    if (m_pid > 0) {
        // The socket closed, so the host is leaving; give it a moment to be reaped.
        int status = 0;
        pid_t done = 0;
        for (int k = 0; k < 100 && (done = ::waitpid(m_pid, &status, WNOHANG)) == 0; ++k)
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        if (done == m_pid) {
            how = exitDescription(status);
            m_pid = -1;
        }
    }
    // The user's code took the host down (a crash in an extension module, os._exit).
    throw UserCodeError(m_label + ": the Python host " + how + " (" + why + ")", {});
}

std::string HostProcess::call(const std::string& request)
{
    std::optional<std::string> reply;
    try {
        writeFrame(m_fd, request);
        reply = readFrame(m_fd);
    } catch (const WireError& e) {
        hostGone(e.what());
    }
    if (!reply)
        hostGone("no reply");
    Reader r(*reply);
    const auto status = static_cast<Status>(r.u8());
    if (status == Status::Ok)
        return reply->substr(1);
    const std::string line = r.text();
    const std::string traceback = r.text();
    const fs::path log = appendToUserCodeLog(line, traceback);
    std::string message = line;
    if (!traceback.empty() && !log.empty())
        message += " (traceback in " + log.string() + ")";
    throw UserCodeError(message, traceback);
}

std::uint32_t HostProcess::create()
{
    const std::lock_guard lock(m_mutex);
    Writer w;
    w.u8(static_cast<std::uint8_t>(Op::Create));
    const std::string reply = call(w.bytes());
    Reader r(reply);
    return r.u32();
}

void HostProcess::reset(std::uint32_t id, std::uint64_t seed, std::vector<float>& obs,
                        std::vector<double>& features)
{
    const std::lock_guard lock(m_mutex);
    Writer w;
    w.u8(static_cast<std::uint8_t>(Op::Reset)).u32(id).u64(seed);
    const std::string reply = call(w.bytes());
    Reader r(reply);
    r.floats(obs);
    r.doubles(features);
}

StepReply HostProcess::step(std::uint32_t id, std::span<const float> action,
                            std::vector<float>& obs, std::vector<double>& features)
{
    const std::lock_guard lock(m_mutex);
    Writer w;
    w.u8(static_cast<std::uint8_t>(Op::Step)).u32(id).floats(action);
    const std::string reply = call(w.bytes());
    Reader r(reply);
    StepReply out;
    out.flags = r.u8();
    out.reward = r.f64();
    r.floats(obs);
    r.doubles(features);
    return out;
}

std::pair<std::string, std::string> HostProcess::scene(std::uint32_t id)
{
    const std::lock_guard lock(m_mutex);
    Writer w;
    w.u8(static_cast<std::uint8_t>(Op::Scene)).u32(id);
    const std::string reply = call(w.bytes());
    Reader r(reply);
    std::string scene = r.text();
    std::string caption = r.text();
    return {std::move(scene), std::move(caption)};
}

std::string HostProcess::caption(std::uint32_t id)
{
    const std::lock_guard lock(m_mutex);
    Writer w;
    w.u8(static_cast<std::uint8_t>(Op::Caption)).u32(id);
    const std::string reply = call(w.bytes());
    Reader r(reply);
    return r.text();
}

void HostProcess::close(std::uint32_t id) noexcept
{
    try {
        const std::lock_guard lock(m_mutex);
        if (m_fd < 0 || m_pid <= 0)
            return;
        Writer w;
        w.u8(static_cast<std::uint8_t>(Op::Close)).u32(id);
        call(w.bytes());
    } catch (...) {
        // A host that is gone has no instance left to close.
    }
}

} // namespace ltlens::env::python
