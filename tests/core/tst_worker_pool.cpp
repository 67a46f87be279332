#include "exec/seeding.h"
#include "exec/worker_pool.h"
#include "util/errors.h"

#include <atomic>
#include <chrono>
#include <random>

#include <QtTest>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

using namespace ltlens::exec;
using namespace std::chrono_literals;

namespace {

// A seeded job whose result depends only on its seed.
double seededWork(std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double sum = 0.0;
    for (int k = 0; k < 20000; ++k)
        sum += u(rng);
    return sum;
}

std::vector<double> runAll(int threads)
{
    WorkerPool pool(threads);
    std::vector<std::string> keys;
    for (int k = 0; k < 40; ++k)
        keys.push_back("candidate-" + std::to_string(k));
    return parallelMap(pool, keys, [](const std::string& key, const JobContext&) {
        return seededWork(deriveSeed(42, key));
    });
}

} // namespace

class TestWorkerPool : public QObject {
    Q_OBJECT
private slots:
    void runsJobsAndReturnsResults()
    {
        WorkerPool pool(2);
        QCOMPARE(pool.threadCount(), 2);
        auto a = pool.submit([](const JobContext&) { return 6 * 7; });
        auto b = pool.submit([](const JobContext&) { return std::string("done"); });
        QCOMPARE(a.get(), 42);
        QCOMPARE(b.get(), std::string("done"));
    }

    void backgroundWorkersRunAtLowerPriority()
    {
        auto niceOfThisThread = [] {
            errno = 0;
            return getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
        };
        const int mine = niceOfThisThread();
        WorkerPool normal(1);
        WorkerPool background(1, WorkerPool::Priority::Background);
        QCOMPARE(normal.submit([&](const JobContext&) { return niceOfThisThread(); }).get(), mine);
        QCOMPARE(background.submit([&](const JobContext&) { return niceOfThisThread(); }).get(),
                 std::min(19, mine + WorkerPool::kBackgroundNice));
        QCOMPARE(niceOfThisThread(), mine); // the caller's priority is untouched
    }

    void sameResultsForOneAndTwoThreads()
    {
        const auto one = runAll(1);
        const auto two = runAll(2);
        QCOMPARE(one.size(), size_t(40));
        QVERIFY(one == two);
        QVERIFY(one[0] != one[1]); // different keys give different seeds
    }

    void seedsDependOnKeyAndExperimentSeed()
    {
        QCOMPARE(deriveSeed(1, "x"), deriveSeed(1, "x"));
        QVERIFY(deriveSeed(1, "x") != deriveSeed(2, "x"));
        QVERIFY(deriveSeed(1, "x") != deriveSeed(1, "y"));
    }

    void cancellingOneRunningJob()
    {
        WorkerPool pool(1);
        std::atomic<bool> started{false};
        auto job = pool.submit([&](const JobContext& ctx) {
            started = true;
            while (true) {
                ctx.throwIfStopped();
                std::this_thread::sleep_for(1ms);
            }
            return 0;
        });
        while (!started)
            std::this_thread::sleep_for(1ms);
        job.cancel();
        QVERIFY_THROWS_EXCEPTION(ltlens::Cancelled, job.get());
        // The pool goes on with the next job.
        auto next = pool.submit([](const JobContext&) { return 1; });
        QCOMPARE(next.get(), 1);
    }

    void cancelAllStopsRunningAndDropsQueued()
    {
        WorkerPool pool(2);
        std::atomic<int> ran{0};
        std::vector<JobHandle<int>> jobs;
        for (int k = 0; k < 20; ++k)
            jobs.push_back(pool.submit([&](const JobContext& ctx) {
                ++ran;
                for (int i = 0; i < 5000; ++i) {
                    ctx.throwIfStopped();
                    std::this_thread::sleep_for(1ms);
                }
                return 0;
            }));
        std::this_thread::sleep_for(20ms);
        const auto before = std::chrono::steady_clock::now();
        pool.cancelAll();
        int cancelled = 0;
        for (auto& j : jobs) {
            try {
                j.get();
            } catch (const ltlens::Cancelled&) {
                ++cancelled;
            }
        }
        QCOMPARE(cancelled, 20);
        QVERIFY(ran <= 2); // queued jobs never started
        QVERIFY(std::chrono::steady_clock::now() - before < 2s);
    }

    void exceptionsReachTheCaller()
    {
        WorkerPool pool(2);
        auto job = pool.submit([](const JobContext&) -> int { throw std::runtime_error("boom"); });
        QVERIFY_THROWS_EXCEPTION(std::runtime_error, job.get());
        std::vector<int> inputs{1, 2, 3};
        QVERIFY_THROWS_EXCEPTION(std::runtime_error,
                                 parallelMap(pool, inputs, [](const int& v, const JobContext&) {
                                     if (v == 2)
                                         throw std::runtime_error("two");
                                     return v;
                                 }));
    }

    void progressIsReported()
    {
        WorkerPool pool(1);
        std::atomic<int> calls{0};
        std::atomic<double> last{0.0};
        auto job = pool.submit(
            [](const JobContext& ctx) {
                for (int k = 1; k <= 4; ++k)
                    ctx.reportProgress(k / 4.0);
                return 0;
            },
            [&](double f) {
                ++calls;
                last = f;
            });
        job.get();
        QCOMPARE(calls.load(), 4);
        QCOMPARE(last.load(), 1.0);
    }

    void waitIdleAndDestructorWithQueuedJobs()
    {
        auto pool = std::make_unique<WorkerPool>(2);
        std::atomic<int> done{0};
        for (int k = 0; k < 10; ++k)
            pool->submit([&](const JobContext&) {
                ++done;
                return 0;
            });
        pool->waitIdle();
        QCOMPARE(done.load(), 10);
        QCOMPARE(pool->pendingJobs(), 0);
        for (int k = 0; k < 10; ++k)
            pool->submit([](const JobContext& ctx) {
                while (!ctx.stopRequested())
                    std::this_thread::sleep_for(1ms);
                return 0;
            });
        pool.reset(); // cancels and joins without hanging
        QVERIFY(true);
    }
};

QTEST_APPLESS_MAIN(TestWorkerPool)
#include "tst_worker_pool.moc"
