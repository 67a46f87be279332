#include "stop_signals.h"

#include <atomic>
#include <csignal>
#include <ctime>
#include <thread>

#include <pthread.h>
#include <unistd.h>

namespace ltlens::cli {

namespace {

std::stop_source& source()
{
    static std::stop_source s;
    return s;
}

std::atomic<int> g_signal{0};

void watch(sigset_t set)
{
    const timespec tick{0, 200'000'000};
    for (;;) {
        const int sig = sigtimedwait(&set, nullptr, &tick);
        if (sig <= 0)
            continue;
        if (g_signal.exchange(sig) != 0)
            _exit(128 + sig); // the second signal: the user does not want to wait
        static const char message[] =
            "ltlens-cli: stopping (running jobs are cancelled; again to quit at once)\n";
        [[maybe_unused]] const auto n = write(STDERR_FILENO, message, sizeof message - 1);
        source().request_stop();
    }
}

} // namespace

void installStopSignals()
{
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    // Detached: it only waits, and the process may end at any time.
    std::thread(watch, set).detach();
}

std::stop_token stopToken()
{
    return source().get_token();
}

int stopSignal()
{
    return g_signal.load();
}

} // namespace ltlens::cli
