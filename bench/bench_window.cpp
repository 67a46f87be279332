// The explorer's two responsiveness figures, measured on the real window (offscreen):
//   - the worst event-loop stall while the paper's search runs (target: < 100 ms);
//   - the time from Cancel to the end of a running exhaustive run (target: < 2 s), five times.
// Usage: bench_window [EXPERIMENT.json]   (default: the bundled capture-the-flag experiment)
// The figures go to docs/performance.md; the tests check behaviour, not these times.
#include "event_wait.h"
#include "latency_probe.h"
#include "main_window.h"
#include "search_controller.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <QApplication>
#include <QElapsedTimer>
#include <QSignalSpy>

namespace {

bool waitFor(const std::function<bool()>& done, int timeoutMs)
{
    QElapsedTimer t;
    t.start();
    while (!done() && t.elapsed() < timeoutMs)
        QCoreApplication::processEvents(QEventLoop::AllEvents, 10);
    return done();
}

} // namespace

int main(int argc, char** argv)
{
    qputenv("QT_QPA_PLATFORM",
            qgetenv("QT_QPA_PLATFORM").isEmpty() ? "offscreen" : qgetenv("QT_QPA_PLATFORM"));
    QApplication app(argc, argv);
    QApplication::setApplicationName("ltlens-bench");
    const QString experiment =
        argc > 1 ? QString(argv[1])
                 : QString(LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json");
    ltlens::gui::MainWindow w;
    w.resize(1400, 900);
    w.show();
    if (!w.openExperiment(experiment, false) || !w.waitUntilIdle(120000) ||
        !w.lastError().isEmpty()) {
        std::fprintf(stderr, "bench_window: %s\n", qPrintable(w.lastError()));
        return 2;
    }
    auto* controller = w.controller();

    QSignalSpy finished(controller, &ltlens::gui::SearchController::runFinished);
    ltlens::gui::LatencyProbe probe(5);
    probe.start();
    controller->startSearch(3, 11);
    waitFor([&] { return finished.count() == 1; }, 600000);
    probe.stop();
    std::printf("event-loop stall while searching (3 starts, %d worker threads, %d ticks of 5 ms): "
                "max %.1f ms, p99 %.1f ms, median %.1f ms\n",
                controller->threads(), probe.ticks(), probe.maxStallMs(),
                probe.quantileStallMs(0.99), probe.quantileStallMs(0.5));

    std::vector<double> cancelMs;
    for (int k = 0; k < 5; ++k) {
        QSignalSpy evaluations(controller, &ltlens::gui::SearchController::evaluationFinished);
        QSignalSpy done(controller, &ltlens::gui::SearchController::runFinished);
        controller->startExhaustive();
        waitFor([&] { return evaluations.count() >= 20; }, 120000);
        QElapsedTimer t;
        t.start();
        w.cancelRun();
        waitFor([&] { return done.count() == 1; }, 60000);
        cancelMs.push_back(static_cast<double>(t.nsecsElapsed()) / 1e6);
        w.waitUntilIdle(60000);
    }
    std::sort(cancelMs.begin(), cancelMs.end());
    std::printf("cancel of a running exhaustive run, until it reports finished (5 runs): median "
                "%.1f ms, max %.1f ms\n",
                cancelMs[cancelMs.size() / 2], cancelMs.back());
    return 0;
}
