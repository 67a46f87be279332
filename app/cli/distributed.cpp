#include "distributed.h"

#include "cluster/coordinator.h"
#include "cluster/input_bundle.h"
#include "cluster/remote_evaluator.h"
#include "cluster/session.h"
#include "cluster/worker.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <cstdio>
#include <filesystem>
#include <optional>

#include <unistd.h>

namespace ltlens::cli {

namespace {

// Where a worker keeps the copies of rank 0's files, below TMPDIR; removed when the worker ends.
class StagingFolder {
public:
    StagingFolder()
    {
        try {
            m_path = std::filesystem::temp_directory_path() /
                     ("ltlens-rank" + std::to_string(cluster::sessionRank()) + "-" +
                      std::to_string(::getpid()));
            std::filesystem::create_directories(m_path);
        } catch (const std::filesystem::filesystem_error& e) {
            throw InputError(std::string("TMPDIR: no folder for the files rank 0 sent (") +
                             e.what() + ")");
        }
    }
    ~StagingFolder()
    {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
    StagingFolder(const StagingFolder&) = delete;
    StagingFolder& operator=(const StagingFolder&) = delete;
    const std::filesystem::path& path() const { return m_path; }

private:
    std::filesystem::path m_path;
};

// The worker's evaluator, from the copies of rank 0's files.
cluster::WorkerSetup buildWorker(const cluster::InputBundle& bundle, RunOptions options,
                                 const std::vector<std::string>& extra,
                                 const std::filesystem::path& root)
{
    cluster::stageBundle(bundle, root);
    for (const auto& f : bundle.files) {
        if (f.role == "experiment")
            options.experiment = cluster::stagedPath(root, f.path).string();
        if (f.role == "policy" && !options.policy.empty())
            options.policy = cluster::stagedPath(root, f.path).string();
    }
    // The evaluator refers to the experiment and the setup, as it does in a single process.
    struct Run {
        Experiment ex;
        search::RunSetup setup;
    };
    auto run = std::make_shared<Run>();
    run->ex = loadWithSettings(options, extra);
    run->setup = search::prepareRun(run->ex, policyOverride(options), stopToken());
    cluster::WorkerSetup w;
    w.evaluator = run->setup.evaluator;
    w.predicates = run->ex.predicates;
    w.threads = threadCount(options);
    w.inputs = cluster::inputsOf(run->ex, policyOverride(options));
    w.keepAlive = run;
    return w;
}

} // namespace

bool isWorkerRank()
{
    return cluster::sessionRank() > 0;
}

int serveAsWorker(const RunOptions& options, const std::vector<std::string>& extra)
{
    std::optional<StagingFolder> folder;
    // Rank 0 speaks for the job, with its own status; a worker that did its part ends with 0.
    cluster::serveCandidates(
        *cluster::sessionChannel(),
        [&](const cluster::InputBundle& b) {
            folder.emplace();
            return buildWorker(b, options, extra, folder->path());
        },
        stopToken());
    return 0;
}

int waitForRankZero()
{
    cluster::awaitJobEnd(*cluster::sessionChannel(), stopToken());
    return 0;
}

Distribution::Distribution(const Experiment& ex, const RunOptions& options)
{
    auto channel = cluster::sessionChannel();
    if (!channel)
        return;
    // Solver states do not travel, and racing trains on rank 0's own evaluator.
    if (ex.learner.warmStart)
        throw InputError(ex.file.string() +
                         ": learner.warm_start: solver states do not travel between MPI ranks; "
                         "leave it off in a job of several ranks");
    if (ex.search.strategy == SearchStrategy::Racing)
        throw InputError(ex.file.string() +
                         ": search.strategy: racing runs in one process; start it without "
                         "mpirun or srun");
    m_coordinator = std::make_unique<cluster::Coordinator>(
        channel, cluster::bundleOf(ex, policyOverride(options)), ex.predicates.names());
}

Distribution::~Distribution() = default;

void Distribution::start(const search::RunSetup& setup)
{
    if (!m_coordinator)
        return;
    m_coordinator->awaitWorkers(stopToken());
    m_remote = std::make_unique<cluster::RemoteEvaluator>(*setup.evaluator, *m_coordinator);
}

const search::Evaluator& Distribution::evaluator(const search::Evaluator& local) const
{
    return m_remote ? static_cast<const search::Evaluator&>(*m_remote) : local;
}

int Distribution::threads(int local) const
{
    return m_coordinator ? m_coordinator->workerThreads() : local;
}

int Distribution::poolThreads(int local) const
{
    return m_coordinator ? m_coordinator->capacity() : local;
}

int Distribution::workers() const
{
    return m_coordinator ? m_coordinator->workers() : 0;
}

std::string Distribution::overheadText() const
{
    if (!m_coordinator)
        return {};
    char text[200];
    std::snprintf(text, sizeof text,
                  "between ranks: %d candidates, %.2f ms each (round trip less the evaluation); "
                  "%d exact twins copied on rank 0",
                  m_coordinator->answered(), 1000.0 * m_coordinator->overheadSeconds(),
                  m_remote ? m_remote->twinsCopied() : 0);
    return text;
}

std::string Distribution::unansweredText() const
{
    if (!m_coordinator)
        return {};
    const auto unanswered = m_coordinator->inFlight();
    if (unanswered.empty())
        return {};
    std::string text = " (unanswered: ";
    for (size_t k = 0; k < unanswered.size(); ++k)
        text += (k ? "; " : "") + unanswered[k];
    return text + ")";
}

} // namespace ltlens::cli
