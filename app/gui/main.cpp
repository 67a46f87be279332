#include "event_wait.h"
#include "exec/allocator.h"
#include "latency_probe.h"
#include "logic/parser.h"
#include "ltlens/version.h"
#include "main_window.h"
#include "policy/policy_file.h"
#include "search_controller.h"
#include "store/run_store.h"
#include "train_target_dialog.h"
#include "util/install_paths.h"

#include <cstdio>

#include <QApplication>
#include <QCommandLineParser>
#include <QDialog>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QFileInfo>
#include <QIcon>
#include <QSettings>
#include <QTimer>

namespace {

// With --trace-slow MS: reports every event whose handling took longer than MS, to find what
// stalls the event loop.
class TracingApplication : public QApplication {
public:
    using QApplication::QApplication;
    double thresholdMs = 0.0;
    bool notify(QObject* receiver, QEvent* event) override
    {
        if (thresholdMs <= 0.0)
            return QApplication::notify(receiver, event);
        QElapsedTimer t;
        t.start();
        const int type = event->type();
        const bool handled = QApplication::notify(receiver, event);
        const double ms = static_cast<double>(t.nsecsElapsed()) / 1e6;
        if (ms > thresholdMs)
            std::fprintf(stderr, "slow event: %.1f ms, type %d, receiver %s '%s'\n", ms, type,
                         receiver->metaObject()->className(), qPrintable(receiver->objectName()));
        return handled;
    }
};

// Screenshots and latency runs need no screen: without a display they render offscreen.
void useOffscreenWhenHeadless(int argc, char** argv)
{
    if (qEnvironmentVariableIsSet("QT_QPA_PLATFORM") || qEnvironmentVariableIsSet("DISPLAY") ||
        qEnvironmentVariableIsSet("WAYLAND_DISPLAY"))
        return;
    for (int k = 1; k < argc; ++k) {
        const QByteArray arg(argv[k]);
        if (arg.startsWith("--screenshot") || arg == "--measure-latency") {
            qputenv("QT_QPA_PLATFORM", "offscreen");
            return;
        }
    }
}

} // namespace

int main(int argc, char** argv)
{
    ltlens::exec::tuneAllocator();
    useOffscreenWhenHeadless(argc, argv);
    TracingApplication app(argc, argv);
    QApplication::setApplicationName("ltlens");
    QApplication::setOrganizationName("ltlens");
    QApplication::setApplicationVersion(ltlens::kVersion);
    QApplication::setWindowIcon(QIcon(":/ltlens.svg"));
    QGuiApplication::setDesktopFileName("ltlens");

    QCommandLineParser parser;
    parser.setApplicationDescription(
        "ltlens: explain a reinforcement-learning policy as F(phi_F) & G(phi_G)");
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument(
        "file", "experiment (.json), results file (results.json) or run store (.db) to open");
    QCommandLineOption screenshot("screenshot",
                                  "render the window offscreen to FILE (PNG) and quit", "FILE");
    QCommandLineOption open("open", "open a finished run (results.json)", "RESULTS");
    QCommandLineOption policy("policy", "target policy file (.ltp or .pt) for the experiment",
                              "POLICY");
    QCommandLineOption select("select", "select the candidate SPEC", "SPEC");
    QCommandLineOption search("search",
                              "run the experiment's search first (with --screenshot: wait for it)");
    QCommandLineOption screenshotAfter(
        "screenshot-after",
        "with --search and --screenshot: take it SECONDS into the run instead of at its end "
        "(a live view), then cancel the run",
        "SECONDS");
    QCommandLineOption screenOption(
        "screen", "rank every candidate by fidelity (Run > Screen); with --screenshot the "
                  "image is of that window");
    QCommandLineOption dark("dark", "use the dark palette");
    QCommandLineOption latency(
        "measure-latency",
        "run the experiment's search (or --exhaustive) with the window open, print the "
        "event loop's worst stall and quit");
    QCommandLineOption exhaustive(
        "exhaustive", "with --measure-latency: the exhaustive run instead of the search");
    QCommandLineOption raise(
        "raise", "bring a panel to the front: results, states, jobs, tree, inspector, experiment",
        "PANEL");
    QCommandLineOption traceSlow("trace-slow",
                                 "report every event that takes longer than MS to handle", "MS");
    QCommandLineOption size("size", "window size WxH (default 1500x950)", "WxH");
    QCommandLineOption storeOption(
        "store", "run store (.db, created when missing): runs re-use and write to it", "STORE");
    QCommandLineOption showRun("show-run", "with --store: show run N of the store", "N");
    QCommandLineOption compareRuns(
        "compare", "with --store: show runs side by side (comma-separated numbers)", "RUNS");
    QCommandLineOption landscapeOption(
        "landscape", "run Run > Landscape after loading (every class, then every start replayed)");
    QCommandLineOption trainTarget(
        "train-target",
        "open Run > Train target for the --select formula (or the experiment's target) and train "
        "it, writing FILE (with --screenshot the image is of its window)",
        "FILE");
    QCommandLineOption trustCode("trust-policy-code",
                                 "run a TorchScript policy's code even where it uses operations "
                                 "outside the allow-list, without asking");
    parser.addOptions({screenshot, screenshotAfter, screenOption, open, policy, select, search,
                       dark, size, latency, exhaustive, traceSlow, raise, storeOption, showRun,
                       compareRuns, landscapeOption, trainTarget, trustCode});
    parser.process(app);
    ltlens::policy::trustAllPolicyCode(parser.isSet(trustCode));
    if (parser.isSet(traceSlow))
        app.thresholdMs = parser.value(traceSlow).toDouble();

    const bool shot = parser.isSet(screenshot);
    if (shot || parser.isSet(latency)) {
        // Screenshots start from the default layout and options, in settings of their own, so
        // the user's saved layout, options and recent files stay as they are.
        QApplication::setApplicationName("ltlens-screenshot");
        QSettings().clear();
    }
    ltlens::gui::MainWindow window;
    if (parser.isSet(dark))
        window.setDarkPalette(true);
    if (parser.isSet(size)) {
        const QStringList wh = parser.value(size).split('x');
        if (wh.size() == 2)
            window.resize(wh[0].toInt(), wh[1].toInt());
    }
    const bool interactive = !shot;
    auto fail = [&](const QString& message) {
        std::fprintf(stderr, "ltlens: %s\n", qPrintable(message));
        return 2;
    };
    const QStringList args = parser.positionalArguments();
    window.show();
    // Before the experiment, so that --search already writes to it; --show-run comes last.
    if (parser.isSet(storeOption) && !window.openStore(parser.value(storeOption), false, 0, true) &&
        shot)
        return fail(window.lastError());
    // Nothing to open: the bundled example, so that a first start shows the method at work.
    const bool nothingGiven = args.isEmpty() && !parser.isSet(open) && !parser.isSet(storeOption);
    const auto example = ltlens::bundledExperiment("ctf_paper");
    const QString first = !args.isEmpty() ? args.front()
                          : nothingGiven && !example.empty()
                              ? QString::fromStdString(example.string())
                              : QString();
    if (!first.isEmpty()) {
        // A store by its content, so that one with any name opens from the desktop.
        const bool isStore =
            first.endsWith(".db") || ltlens::store::isSqliteFile(first.toStdString());
        const bool opened = isStore ? window.openStore(first, interactive)
                                    : window.openExperiment(first, interactive);
        if (!opened && shot)
            return fail(window.lastError());
        window.waitUntilIdle(120000);
        if (shot && !window.lastError().isEmpty())
            return fail(window.lastError());
        if (parser.isSet(policy)) {
            window.openPolicy(parser.value(policy), interactive);
            window.waitUntilIdle(120000);
        }
        if (parser.isSet(latency)) {
            if (!window.lastError().isEmpty())
                return fail(window.lastError());
            ltlens::gui::LatencyProbe probe(5);
            QElapsedTimer clock;
            clock.start();
            probe.start();
            if (parser.isSet(exhaustive))
                window.startExhaustive();
            else
                window.startSearch();
            window.waitUntilIdle(3600000);
            probe.stop();
            std::printf(
                "event-loop stall during the %s (%.1f s, %d worker threads, %d ticks of 5 ms): "
                "max %.1f ms, p99 %.1f ms, median %.1f ms\n",
                parser.isSet(exhaustive) ? "exhaustive run" : "search", clock.elapsed() / 1e3,
                window.controller()->threads(), probe.ticks(), probe.maxStallMs(),
                probe.quantileStallMs(0.99), probe.quantileStallMs(0.5));
            return 0;
        }
        if (parser.isSet(landscapeOption)) {
            window.startLandscape();
            if (shot)
                window.waitUntilIdle(3600000);
        }
        if (parser.isSet(search)) {
            window.startSearch();
            if (shot && parser.isSet(screenshotAfter))
                ltlens::gui::runEventsFor(
                    static_cast<int>(1000 * parser.value(screenshotAfter).toDouble()));
            else if (shot)
                window.waitUntilIdle(600000);
        }
    }
    if (parser.isSet(open) && !window.openResults(parser.value(open), interactive) && shot)
        return fail(window.lastError());
    if (parser.isSet(showRun) &&
        !window.showStoredRun(parser.value(showRun).toLongLong(), interactive) && shot)
        return fail(window.lastError());
    if (parser.isSet(compareRuns)) {
        std::vector<std::int64_t> ids;
        for (const auto& part : parser.value(compareRuns).split(',', Qt::SkipEmptyParts))
            ids.push_back(part.trimmed().toLongLong());
        if (!window.compareStoredRuns(ids, interactive, shot) && shot)
            return fail(window.lastError());
        if (shot) {
            // The side-by-side view is its own window: the screenshot is of it.
            auto* dialog = window.findChild<QDialog*>("runCompare");
            QApplication::processEvents();
            if (!dialog || !dialog->grab().save(parser.value(screenshot)))
                return fail(QString("cannot write %1").arg(parser.value(screenshot)));
            return 0;
        }
    }
    if (parser.isSet(screenOption)) {
        window.startScreen();
        window.waitUntilIdle(600000);
        if (shot) {
            ltlens::gui::runEventsFor(500);
            auto* dialog = window.findChild<QDialog*>("screen");
            if (!dialog || !dialog->grab().save(parser.value(screenshot)))
                return fail(window.lastError().isEmpty()
                                ? QString("cannot write %1").arg(parser.value(screenshot))
                                : window.lastError());
            return 0;
        }
    }
    if (parser.isSet(select)) {
        try {
            const auto& ex = window.controller()->experiment();
            if (!ex.predicates.empty())
                window.selectCandidate(ltlens::logic::parseExplanation(
                    parser.value(select).toStdString(), ex.predicates));
        } catch (const std::exception& e) {
            if (shot)
                return fail(QString::fromStdString(e.what()));
        }
        window.waitUntilIdle(5000);
    }
    if (parser.isSet(trainTarget)) {
        auto* dialog = window.openTrainTarget();
        if (!dialog)
            return fail(window.lastError().isEmpty() ? QString("no experiment to train for")
                                                     : window.lastError());
        dialog->setOutput(parser.value(trainTarget));
        if (!dialog->start() && shot)
            return fail(dialog->status());
        if (shot) {
            if (parser.isSet(screenshotAfter))
                ltlens::gui::runEventsFor(
                    static_cast<int>(1000 * parser.value(screenshotAfter).toDouble()));
            else
                ltlens::gui::waitForEvents([&] { return !dialog->isTraining(); }, 3600000);
            ltlens::gui::runEventsFor(500);
            if (!dialog->grab().save(parser.value(screenshot)))
                return fail(QString("cannot write %1").arg(parser.value(screenshot)));
            return 0;
        }
    }
    if (parser.isSet(raise)) {
        auto* dock = window.findChild<QDockWidget*>("dock." + parser.value(raise));
        if (!dock)
            return fail(QString("no panel '%1'").arg(parser.value(raise)));
        dock->show();
        dock->raise();
    }
    if (shot) {
        // Let queued breakdowns and repaints arrive.
        // A selected candidate's breakdown may need a whole RL training; a screenshot waits for
        // it, unless the breakdown failed.
        if (parser.isSet(select))
            ltlens::gui::waitForEvents(
                [&] {
                    return !window.controller()->isReady() || window.showsSelectedStates() ||
                           !window.lastError().isEmpty();
                },
                600000);
        ltlens::gui::runEventsFor(1500);
        if (!window.grab().save(parser.value(screenshot)))
            return fail(QString("cannot write %1").arg(parser.value(screenshot)));
        return 0;
    }
    return QApplication::exec();
}
