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
std::atomic<bool> g_quiet{false};

// How long a stop request may go unanswered before the process ends without finishing: the
// phases check the stop token within a second or two (docs/cli.md), and this bounds the few
// calls that cannot be interrupted (labelling every state for a formula, a large layer's QR).
constexpr int kGraceTicks = 25; // x 200 ms = 5 s

void watch(sigset_t set)
{
    const timespec tick{0, 200'000'000};
    int waited = 0;
    for (;;) {
        const int sig = sigtimedwait(&set, nullptr, &tick);
        if (sig <= 0) {
            const int pending = g_signal.load();
            if (pending != 0 && ++waited >= kGraceTicks) {
                static const char late[] =
                    "ltlens-cli: stopped (the running phase did not answer within 5 s)\n";
                [[maybe_unused]] const auto n = write(STDERR_FILENO, late, sizeof late - 1);
                _exit(128 + pending);
            }
            continue;
        }
        if (g_signal.exchange(sig) != 0)
            _exit(128 + sig); // the second signal: the user does not want to wait
        static const char message[] =
            "ltlens-cli: stopping (running jobs are cancelled; again to quit at once)\n";
        if (!g_quiet.load()) {
            [[maybe_unused]] const auto n = write(STDERR_FILENO, message, sizeof message - 1);
        }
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

void quietStopMessages()
{
    g_quiet.store(true);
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
