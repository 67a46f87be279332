#include "run_common.h"

#include "commands.h"
#include "policy/policy_file.h"
#include "util/atomic_file.h"
#include "util/errors.h"
#include "util/install_paths.h"
#include "util/memory_limit.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include <unistd.h>

namespace ltlens::cli {

void addRunOptions(CLI::App* cmd, RunOptions& o)
{
    cmd->add_option("experiment", o.experiment, "experiment file (.json)")->required();
    cmd->add_option("--policy", o.policy,
                    "target policy file (weights-only or TorchScript), instead of the "
                    "experiment's target");
    cmd->add_flag("--trust-policy-code", o.trustPolicyCode,
                  "run a TorchScript policy's code even where it uses operations outside the "
                  "allow-list (files, printing, loops; docs/policy-files.md)");
    cmd->add_option("--set", o.settings,
                    "override an experiment field, e.g. --set learner.temperature=0.01")
        ->take_all();
    cmd->add_option("--threads", o.threads, "worker threads (default: all cores)")
        ->check(CLI::Range(1, 256));
    cmd->add_flag("--quiet", o.quiet, "no progress output");
    cmd->add_option("--memory-limit", o.memoryLimit,
                    "memory the run may plan for, e.g. 4G (default: LTLENS_MEMORY_LIMIT, else 8G)");
}

CLI::Validator seedRange()
{
    return CLI::Validator(
        [](std::string& text) -> std::string {
            const std::string shown = text.size() > 24 ? text.substr(0, 24) + "..." : text;
            long double value = 0;
            size_t used = 0;
            try {
                value = std::stold(text, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used != text.size() || used == 0)
                return "'" + shown + "' is not an integer; give a seed from 0 to 9e18";
            if (value < 0)
                return shown + " is negative; give a seed from 0 to 9e18";
            if (value > 9.0e18L)
                return shown + " is too large; give a seed from 0 to 9e18";
            return {};
        },
        "SEED in [0, 9e18]", "seed");
}

std::string scoreText(const search::CandidateEvaluation& e)
{
    char buf[96];
    if (e.rankedByGap)
        std::snprintf(buf, sizeof buf, "gap %.3e (temperature %.3g)", e.gap, e.gapTemperature);
    else
        std::snprintf(buf, sizeof buf, "wkl %.3e", e.wkl);
    return buf;
}

void warnAboutTarget(const search::RunSetup& setup)
{
    if (setup.uniformTarget)
        std::cerr << "ltlens-cli: warning: the target policy is uniform in (nearly) every state; "
                     "wKL cannot rank candidates with it\n";
}

void addStoreOptions(CLI::App* cmd, StoreChoice& o, bool hasOut)
{
    auto* store = cmd->add_option(
        "--store", o.file,
        hasOut ? "run store (SQLite) to resume from and write to (default: DIR/store.db)"
               : "run store (SQLite) to re-use evaluations from and write to");
    if (hasOut)
        cmd->add_flag("--no-store", o.none, "keep nothing in a run store")->excludes(store);
}

std::optional<std::filesystem::path> storeFile(const StoreChoice& o, const std::string& out)
{
    if (o.none)
        return std::nullopt;
    if (!o.file.empty())
        return std::filesystem::path(o.file);
    if (out.empty())
        return std::nullopt;
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec)
        throw InputError(out + ": cannot create the output folder (" + ec.message() + ")");
    return std::filesystem::path(out) / "store.db";
}

Experiment loadWithSettings(const RunOptions& o, const std::vector<std::string>& extra)
{
    policy::trustAllPolicyCode(o.trustPolicyCode);
    if (!o.memoryLimit.empty())
        setMemoryLimit(parseByteSize(o.memoryLimit, "--memory-limit"));
    std::vector<std::string> all = o.settings;
    all.insert(all.end(), extra.begin(), extra.end());
    return loadExperiment(experimentFile(o.experiment), all);
}

std::string experimentFile(const std::string& given)
{
    std::error_code ec;
    if (std::filesystem::exists(given, ec))
        return given;
    const auto bundled = bundledExperiment(given);
    return bundled.empty() ? given : bundled.string();
}

std::optional<std::filesystem::path> policyOverride(const RunOptions& o)
{
    if (o.policy.empty())
        return std::nullopt;
    return std::filesystem::path(o.policy);
}

void requireWritable(const std::string& file, const std::string& option)
{
    requireWritableFile(file, option);
}

void requireOutputFolder(const std::string& folder)
{
    requireWritableFolder(folder, "--out");
}

int threadCount(const RunOptions& o)
{
    if (o.threads > 0)
        return o.threads;
    return std::max(1u, std::thread::hardware_concurrency());
}

struct Progress::Impl {
    bool quiet;
    bool tty;
    int total = 0;
    int done = 0;
    int computed = 0;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point lastDraw{};
    std::mutex mutex;
    bool drawn = false;
};

Progress::Progress(bool quiet)
    : m_impl(std::make_unique<Impl>())
{
    m_impl->quiet = quiet;
    m_impl->tty = isatty(STDERR_FILENO) != 0;
}

Progress::~Progress()
{
    if (m_impl->drawn && m_impl->tty)
        std::cerr << "\n";
}

void Progress::setTotal(int total)
{
    std::lock_guard lock(m_impl->mutex);
    m_impl->total = total;
}

void Progress::evaluated(const search::CandidateEvaluation& e, bool cached)
{
    if (m_impl->quiet)
        return;
    std::lock_guard lock(m_impl->mutex);
    ++m_impl->done;
    if (!cached)
        ++m_impl->computed;
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - m_impl->start).count();
    if (m_impl->tty) {
        if (now - m_impl->lastDraw < std::chrono::milliseconds(100) &&
            m_impl->done != m_impl->total)
            return;
        m_impl->lastDraw = now;
        char buf[200];
        if (m_impl->total > 0) {
            const int width = 30;
            const int filled = std::min(width, m_impl->done * width / std::max(1, m_impl->total));
            std::snprintf(buf, sizeof buf, "\r[%-*s] %d/%d evaluated, %.1f s", width,
                          std::string(static_cast<size_t>(filled), '#').c_str(), m_impl->done,
                          m_impl->total, elapsed);
        } else {
            std::snprintf(buf, sizeof buf, "\r%d candidates evaluated (%d computed), %.1f s",
                          m_impl->done, m_impl->computed, elapsed);
        }
        std::cerr << buf << std::flush;
        m_impl->drawn = true;
    } else if (!cached) {
        std::cerr << "evaluated " << e.spec << " " << scoreText(e)
                  << (e.passedFilter ? "" : " (filtered out)") << "\n";
    }
}

void Progress::line(const std::string& text)
{
    if (m_impl->quiet)
        return;
    std::lock_guard lock(m_impl->mutex);
    if (m_impl->drawn && m_impl->tty) {
        std::cerr << "\n";
        m_impl->drawn = false;
    }
    std::cerr << text << "\n";
}

} // namespace ltlens::cli
