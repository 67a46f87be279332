// The explorer driven through its real controller and signals (offscreen).
#include "distribution_view.h"
#include "event_wait.h"
#include "experiment/experiment.h"
#include "experiment_panel.h"
#include "inspector_widget.h"
#include "jobs_model.h"
#include "jobs_panel.h"
#include "latency_probe.h"
#include "lattice_view.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "logic/space.h"
#include "main_window.h"
#include "results_table_model.h"
#include "run_compare_dialog.h"
#include "scene_view.h"
#include "screen_dialog.h"
#include "search/run_setup.h"
#include "search_controller.h"
#include "search_tree_view.h"
#include "states_table_model.h"
#include "store/run_result.h"
#include "store/run_store.h"
#include "support/csv_file.h"
#include "support/test_timing.h"
#include "support/walk_experiment.h"
#include "train_target_dialog.h"

#include <nlohmann/json.hpp>

#include <QAbstractItemDelegate>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QProcess>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QSplitter>
#include <QStatusBar>
#include <QTableView>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTextBrowser>
#include <QTimer>
#include <QTreeWidget>
#include <QValidator>
#include <QtTest>

#include <sys/stat.h>
#include <unistd.h>

using namespace ltlens;
using ltlens::testing::readCsv;

namespace {

const QString kExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";

// Timeouts stretch in sanitizer builds (support/test_timing.h).
bool waitFor(const std::function<bool()>& condition, int timeoutMs)
{
    return gui::waitForEvents(condition, ltlens::testing::scaledMs(timeoutMs));
}

bool writeJson(const QString& path, const nlohmann::json& j)
{
    QFile out(path);
    return out.open(QIODevice::WriteOnly) && out.write(QByteArray::fromStdString(j.dump())) >= 0;
}

// The shipped navigation experiment with few judged states and episodes, its target given by
// an absolute path (the copy lives elsewhere); the full PPO budget.
nlohmann::json smallNavigationExperiment()
{
    QFile in(LTLENS_SOURCE_DIR "/resources/experiments/navigation_ltl.json");
    if (!in.open(QIODevice::ReadOnly))
        return {};
    auto j = nlohmann::json::parse(in.readAll().toStdString());
    j["evaluation"]["samples"] = 200;
    j["evaluation"]["episodes"] = 8;
    j["target"]["policy"] = LTLENS_SOURCE_DIR "/resources/policies/navigation_ltl_target.pt";
    return j;
}

// Three predicates on a 4x6 board with a soft value iteration target: every class in seconds.
nlohmann::json tinyCtfExperiment(const std::string& name)
{
    return {{"name", name},
            {"environment",
             {{"type", "ctf"}, {"map", LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt"}}},
            {"predicates",
             {{{"name", "psi_ba_ra"}, {"feature", "d_ba_ra"}, {"threshold", 1.5}},
              {{"name", "psi_ba_rf"}, {"feature", "d_ba_rf"}, {"threshold", 1.0}},
              {{"name", "psi_ba_bt"}, {"feature", "d_ba_bt"}, {"threshold", 1.0}}}},
            {"target",
             {{"spec", "F(psi_ba_rf) & G(!psi_ba_ra | psi_ba_bt)"},
              {"learner", {{"type", "soft-vi"}, {"temperature", 0.02}}}}}};
}

QString readAll(const QString& path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return QString::fromUtf8(f.readAll());
}

} // namespace

class TestMainWindow : public QObject {
    Q_OBJECT
private slots:
    void initTestCase()
    {
        QCoreApplication::setOrganizationName("ltlens-tests");
        QCoreApplication::setApplicationName("tst_main_window");
        QSettings().clear();
    }

    void opensTheBundledExperiment()
    {
        gui::MainWindow w;
        w.show();
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
        QVERIFY(w.windowTitle().contains("ctf-paper"));
        auto* lattice = w.findChild<widgets::LatticeView*>();
        QVERIFY(lattice);
        QCOMPARE(lattice->nodeCount(), 1408);
        // Opening selects the target spec; its breakdown's solve scores it too, so the
        // inspector shows its wKL without an Evaluate, and no run's progress moves.
        const auto target = w.controller()->setup()->targetSpec;
        QVERIFY(target);
        QVERIFY(waitFor([&] { return w.showsSelectedStates(); }, 30000));
        QVERIFY(waitFor(
            [&] { return w.controller()->evaluation(logic::canonicalKey(*target)).has_value(); },
            5000));
        const double wkl = w.controller()->evaluation(logic::canonicalKey(*target))->wkl;
        auto* inspector = w.findChild<widgets::InspectorWidget*>();
        QVERIFY(waitFor(
            [&] {
                for (auto* label : inspector->findChildren<QLabel*>())
                    if (label->text().contains(QString::number(wkl, 'e', 3)))
                        return true;
                return false;
            },
            5000));
        QVERIFY(w.controller()->rankedEvaluations().size() == 1);
    }

    // A tiny search through the real signals: tree and lattice gain nodes, selection shows the
    // candidate's numbers, exports match the core exporters.
    void tinySearchSelectAndExport()
    {
        gui::MainWindow w;
        w.show();
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        auto* controller = w.controller();
        auto* tree = w.findChild<widgets::SearchTreeView*>();
        auto* lattice = w.findChild<widgets::LatticeView*>();
        QSignalSpy evaluations(controller, &gui::SearchController::evaluationFinished);
        QSignalSpy steps(controller, &gui::SearchController::stepFinished);
        QSignalSpy finished(controller, &gui::SearchController::runFinished);
        // The status bar's progress bar shows only while a run goes.
        auto* progress = w.findChild<QProgressBar*>();
        QVERIFY(progress);
        QVERIFY(!progress->isVisible());
        controller->startSearch(2, 3);
        controller->setPaused(true); // so the run cannot end before the bar's next update
        QVERIFY(waitFor([&] { return progress->isVisible(); }, 5000));
        controller->setPaused(false);
        QVERIFY(waitFor([&] { return finished.count() == 1; }, 120000));
        QVERIFY(waitFor([&] { return !progress->isVisible(); }, 5000));
        QVERIFY(evaluations.count() > 10);
        QVERIFY(steps.count() >= 2);
        QVERIFY(tree->nodeCount() > 10);
        // Every computed evaluation of the run is a finished job with its convergence curve.
        auto* jobs = w.findChild<widgets::JobsPanel*>();
        QVERIFY(jobs);
        const int computed = static_cast<int>(
            std::count_if(evaluations.begin(), evaluations.end(),
                          [](const QList<QVariant>& a) { return !a.at(2).toBool(); }));
        QCOMPARE(jobs->model()->count(widgets::JobsModel::State::Done), computed);
        QCOMPARE(jobs->model()->count(widgets::JobsModel::State::Running), 0);
        QVERIFY(jobs->showCurveOf(0) ||
                jobs->model()->at(0)->state == widgets::JobsModel::State::Cached);
        const auto ranked = controller->rankedEvaluations();
        QVERIFY(!ranked.empty());
        // The lattice coloured every evaluated node.
        int coloured = 0;
        const auto grey = lattice->nodeColour(logic::CanonicalKey{0, 0});
        Q_UNUSED(grey);
        for (const auto& e : ranked)
            coloured += lattice->nodeColour(e.key).has_value() ? 1 : 0;
        QCOMPARE(coloured, static_cast<int>(ranked.size()));

        // Select the best: the inspector shows its wKL, the distribution view its breakdown.
        const auto best = ranked.front();
        // (When the best is the target spec, opening has shown its breakdown already.)
        w.selectCandidate(best.canonical);
        auto* statesCaption = w.findChild<QLabel*>("statesCaption");
        QVERIFY(waitFor([&] { return statesCaption->text().contains("evaluated states"); }, 30000));
        QVERIFY(statesCaption->text().contains(QString::fromStdString(
            logic::canonicalString(best.canonical, controller->experiment().predicates.names()))));
        QCoreApplication::processEvents();
        auto* inspector = w.findChild<widgets::InspectorWidget*>();
        QVERIFY(inspector->current().has_value());
        QCOMPARE(logic::canonicalKey(*inspector->current()), best.key);
        // In the default window the tree's labels are at least 9 pt and its whole shape is in
        // view or in the overview; the selected class is never folded away.
        QCOMPARE(w.size(), QSize(1500, 950));
        QVERIFY(tree->formulaPixels() * 72.0 / tree->logicalDpiY() >= 9.0 - 1e-9);
        bool allInView = true;
        int selectedNodes = 0;
        for (int start : tree->starts()) {
            const auto& nodes = tree->tree(start)->nodes();
            for (int k = 0; k < static_cast<int>(nodes.size()); ++k) {
                const auto r = tree->nodeRect(start, k);
                if (r)
                    allInView = allInView && QRectF(tree->rect()).contains(*r);
                if (nodes[static_cast<size_t>(k)].key == best.key) {
                    QVERIFY(r.has_value());
                    ++selectedNodes;
                }
            }
        }
        QVERIFY(selectedNodes > 0);
        QVERIFY(allInView || tree->overviewRect().has_value());
        bool shown = false;
        for (auto* label : inspector->findChildren<QLabel*>())
            shown = shown || label->text().contains(QString::number(best.wkl, 'e', 3));
        QVERIFY(shown);
        auto* states = w.findChild<widgets::StatesTableModel*>();
        QVERIFY(states->breakdown());
        QCOMPARE(states->rowCount(), best.evaluatedStates);
        auto* dist = w.findChild<widgets::DistributionView*>();
        const auto shownTarget = dist->targetValues();
        QCOMPARE(shownTarget.size(), size_t(5));
        double sum = 0;
        for (double v : dist->candidateValues())
            sum += v;
        QVERIFY(std::abs(sum - 1.0) < 1e-9);
        // The shown row is the state with the largest contribution.
        const auto* b = states->breakdown();
        size_t top = 0;
        for (size_t k = 0; k < b->contribution.size(); ++k)
            if (b->contribution[k] > b->contribution[top])
                top = k;
        for (size_t a = 0; a < 5; ++a)
            QCOMPARE(shownTarget[a], b->targetProbabilities[top][a]);

        // Exports equal the core exporters' output.
        QTemporaryDir dir;
        const auto run = controller->result();
        QVERIFY(w.exportTable(dir.filePath("t.csv")));
        QCOMPARE(readAll(dir.filePath("t.csv")),
                 QString::fromStdString(store::evaluationsCsv(run)));
        QVERIFY(w.exportTable(dir.filePath("t.md")));
        QCOMPARE(readAll(dir.filePath("t.md")), QString::fromStdString(store::tableMarkdown(run)));
        QVERIFY(w.exportTable(dir.filePath("t.tex")));
        QCOMPARE(readAll(dir.filePath("t.tex")), QString::fromStdString(store::tableLatex(run)));
        QVERIFY(w.exportTable(dir.filePath("t.json")));
        QVERIFY(readAll(dir.filePath("t.json")).contains("\"searches\""));
        QVERIFY(!w.exportTable(dir.filePath("t.xyz")));
        // The states table as CSV: a row per evaluated state, the shown row first.
        QVERIFY2(w.exportStates(dir.filePath("states.csv")), qPrintable(w.lastError()));
        const auto stateRows = readCsv(dir.filePath("states.csv"));
        QCOMPARE(stateRows.size(), best.evaluatedStates + 1);
        QCOMPARE(stateRows[0][5], QString("contribution"));
        QVERIFY(std::abs(stateRows[1][5].toDouble() - b->contribution[top]) <=
                1e-9 * b->contribution[top]);
        QVERIFY(!w.exportStates(dir.filePath("missing/states.csv")));
        QVERIFY2(w.lastError().startsWith(dir.filePath("missing/states.csv") + ": cannot write ("),
                 qPrintable(w.lastError()));

        // The results file opens again without recomputing.
        store::writeRunFiles(run, dir.filePath("run").toStdString());
        gui::MainWindow other;
        QVERIFY(other.openResults(dir.filePath("run/results.json"), false));
        auto* results = other.findChild<widgets::ResultsTableModel*>();
        QCOMPARE(results->rowCount(), static_cast<int>(run.evaluations.size()));
        QCOMPARE(other.findChild<widgets::LatticeView*>()->nodeCount(), 1408);
        QVERIFY(!other.exportStates(dir.filePath("none.csv")));
        QVERIFY2(other.lastError().contains("no states are shown"), qPrintable(other.lastError()));
        QVERIFY(!QFile::exists(dir.filePath("none.csv")));
    }

    // The window keeps its event loop turning while a search runs; the worst stall is printed
    // here and measured against its 100 ms target by bench/bench_window.
    void responsiveWhileSearching()
    {
        if (ltlens::testing::slowdown() > 1)
            QSKIP("event-loop stalls measure the sanitizer in this build, not the window");
        gui::MainWindow w;
        w.resize(1400, 900);
        w.show();
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
        gui::LatencyProbe probe(5);
        probe.start();
        w.controller()->startSearch(3, 11);
        QVERIFY(waitFor([&] { return finished.count() == 1; }, 180000));
        probe.stop();
        qInfo("event-loop stall while searching: max %.1f ms, p99 %.1f ms over %d ticks",
              probe.maxStallMs(), probe.quantileStallMs(0.99), probe.ticks());
        QVERIFY(probe.ticks() > 50);
    }

    // On-demand evaluations are jobs that can be cancelled one by one.
    void onDemandJobsCanBeCancelled()
    {
        gui::MainWindow w;
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        auto* c = w.controller();
        const auto& names = c->experiment().predicates;
        QSignalSpy done(c, &gui::SearchController::jobFinished);
        QSignalSpy failedJobs(c, &gui::SearchController::jobFailed);
        // Three jobs on a pool of c->threads() workers: the last is still queued when cancelled.
        std::vector<int> ids;
        for (const char* spec : {"F(psi_ba_rf) & G(!psi_ba_ra)", "F(psi_ba_rf) & G(psi_ba_bt)",
                                 "F(psi_ba_bt) & G(!psi_ra_bf)", "F(psi_ra_bf) & G(psi_ba_bt)"})
            ids.push_back(c->evaluateSpec(logic::parseExplanation(spec, names)));
        c->cancelJob(ids.back());
        QVERIFY(waitFor([&] { return done.count() + failedJobs.count() == 4; }, 60000));
        QCOMPARE(failedJobs.count(), 1);
        QCOMPARE(failedJobs.front().at(0).toInt(), ids.back());
        QVERIFY(failedJobs.front().at(2).toBool());
        QVERIFY(!c->evaluation(
            logic::canonicalKey(logic::parseExplanation("F(psi_ra_bf) & G(psi_ba_bt)", names))));
        QVERIFY(c->evaluation(
            logic::canonicalKey(logic::parseExplanation("F(psi_ba_rf) & G(psi_ba_bt)", names))));
    }

    void inspectorShowsParseErrorsInPlace()
    {
        gui::MainWindow w;
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        auto* inspector = w.findChild<widgets::InspectorWidget*>();
        inspector->edit()->setText("F(psi_ba_rf & ) & G(psi_ba_ra)");
        QVERIFY(!inspector->parseInput());
        QVERIFY(inspector->errorText().contains("column 15"));
        inspector->edit()->setText("F(psi_nope) & G(psi_ba_ra)");
        QVERIFY(!inspector->parseInput());
        QVERIFY(inspector->errorText().contains("unknown predicate"));
        inspector->edit()->setText("F(psi_ba_rf) & G(!psi_ba_ra)");
        QVERIFY(inspector->parseInput().has_value());
        QVERIFY(inspector->errorText().isEmpty());
    }

    void experimentPanelValidatesNextToTheField()
    {
        gui::MainWindow w;
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        auto* panel = w.findChild<gui::ExperimentPanel*>();
        QVERIFY(panel->overrides().empty());
        panel->showError("exp.json: learner.gamma: value 1.5 is outside [0, 1)");
        QCOMPARE(panel->errorFor("learner.gamma"), QString("value 1.5 is outside [0, 1)"));
        QVERIFY(panel->errorFor("search.starts").isEmpty());
    }

    // Run > Landscape evaluates every class and replays the search from every start; the
    // summary gives the single-start success and where single starts end.
    void landscapeSummarisesSingleStarts()
    {
        QTemporaryDir dir;
        const nlohmann::json j = tinyCtfExperiment("tiny landscape");
        const QString file = dir.filePath("landscape.json");
        QVERIFY(writeJson(file, j));
        gui::MainWindow w;
        w.show();
        QVERIFY(w.openExperiment(file, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
        w.startLandscape();
        QVERIFY(waitFor([&] { return finished.count() == 1; }, ltlens::testing::scaledMs(120000)));
        const auto run = w.controller()->result();
        QCOMPARE(QString::fromStdString(run.command), QString("landscape"));
        QVERIFY(run.landscape.has_value());
        const auto& l = *run.landscape;
        QCOMPARE(w.controller()->rankedEvaluations().size(),
                 static_cast<size_t>(w.controller()->space()->classCount()));
        QVERIFY(l.vectorStarts > 0 && l.successVectors >= 0.0 && l.successVectors <= 1.0);
        int ends = 0;
        for (const auto& optimum : l.optima)
            ends += optimum.vectorStarts;
        QVERIFY(ends > 0 && ends <= l.vectorStarts); // a start whose every candidate failed the
                                                     // return filter ends nowhere
        auto* summary = w.findChild<QTextBrowser*>("summary");
        QVERIFY(summary);
        const QString text = summary->toPlainText();
        QVERIFY2(
            text.contains(
                QString("finds the optimum with probability %1").arg(l.successVectors, 0, 'f', 3)),
            qPrintable(text));
        QVERIFY(text.contains(QString::fromStdString(l.optima.front().spec)));
    }

    // A run ranked by the optimality gap says so: the results column, the inspector (with the
    // step's temperature and the paper's wKL beside the gap), the summary.
    void aGapRunShowsTheGap()
    {
        QTemporaryDir dir;
        auto j = tinyCtfExperiment("tiny gap");
        j["evaluation"] = {{"score", "optimality-gap"}};
        const QString file = dir.filePath("gap.json");
        QVERIFY(writeJson(file, j));
        gui::MainWindow w;
        w.show();
        QVERIFY(w.openExperiment(file, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        auto* panel = w.findChild<gui::ExperimentPanel*>();
        QVERIFY(panel->overrides().empty());
        QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
        w.controller()->startExhaustive();
        QVERIFY(waitFor([&] { return finished.count() == 1; }, 60000));
        const auto ranked = w.controller()->rankedEvaluations();
        QVERIFY(!ranked.empty());
        QVERIFY(ranked.front().rankedByGap);
        QCOMPARE(QString::fromStdString(ranked.front().spec),
                 QString("F(psi_ba_rf) & G(!psi_ba_ra|psi_ba_bt)"));
        QVERIFY(ranked.front().gap < 1e-9);
        auto* results = w.findChild<widgets::ResultsTableModel*>();
        QCOMPARE(
            results->headerData(widgets::ResultsTableModel::Wkl, Qt::Horizontal, Qt::DisplayRole)
                .toString(),
            QString("Gap"));
        w.selectCandidate(ranked.front().canonical);
        auto* inspector = w.findChild<widgets::InspectorWidget*>();
        const QRegularExpression paperWkl("paper's wKL</td><td>[0-9]");
        QVERIFY2(waitFor([&] { return inspector->numbersText().contains(paperWkl); }, 30000),
                 qPrintable(inspector->numbersText()));
        const QString numbers = inspector->numbersText();
        QVERIFY2(numbers.contains("<td>gap</td>") && numbers.contains("temperature"),
                 qPrintable(numbers));
        // Back to the paper's score from the panel.
        auto* score = panel->findChild<QComboBox*>("evaluation.score");
        QVERIFY(score);
        score->setCurrentText("wkl");
        QCOMPARE(panel->overrides(), std::vector<std::string>{"evaluation.score=wkl"});
    }

    // On a simulator the gap is estimated: its replicates show as the gap's, not as trainings,
    // and the states panel says what its KL column holds.
    void aSimulatorGapRunShowsItsReplicates()
    {
        QTemporaryDir dir;
        auto j = smallNavigationExperiment();
        j["evaluation"] = {{"score", "optimality-gap"},
                           {"samples", 40},
                           {"gap_states", 8},
                           {"gap_actions", 4},
                           {"gap_rollouts", 2},
                           {"gap_replicates", 2},
                           {"episodes", 8}};
        const QString file = dir.filePath("gap.json");
        QVERIFY(writeJson(file, j));
        gui::MainWindow w;
        w.show();
        QVERIFY(w.openExperiment(file, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(120000)));
        QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
        w.controller()->startExhaustive();
        QVERIFY(waitFor([&] { return finished.count() == 1; }, 120000));
        const auto ranked = w.controller()->rankedEvaluations();
        QVERIFY(!ranked.empty());
        QVERIFY(ranked.front().rankedByGap);
        QCOMPARE(static_cast<int>(ranked.front().replicateWkl.size()), 2);
        // The window's run is the core's, number for number: the same sampled states, branches
        // and gap as the CLI computes for the file.
        const auto setup =
            search::prepareRun(parseExperiment(j.dump(), file.toStdString()), std::nullopt);
        QCOMPARE(setup.evaluator->evaluate(ranked.front().canonical).gap, ranked.front().gap);
        w.selectCandidate(ranked.front().canonical);
        auto* inspector = w.findChild<widgets::InspectorWidget*>();
        QVERIFY2(
            waitFor([&] { return inspector->numbersText().contains("colspan=3>gap "); }, 30000),
            qPrintable(inspector->numbersText()));
        // No policy of its own: the fidelity row names the target and a random policy only.
        QVERIFY(!inspector->numbersText().contains("this policy"));
        // Averaged estimates: none is set in bold as a kept training would be.
        QVERIFY2(inspector->numbersText().contains(QRegularExpression("colspan=3>gap [^<]*</td>")),
                 qPrintable(inspector->numbersText()));
        auto* caption = w.findChild<QLabel*>("statesCaption");
        QVERIFY(waitFor([&] { return caption->text().contains("optimality gap"); }, 30000));
    }

    void experimentPanelKeepsTheComparison()
    {
        // Built, not written as a raw string: moc cannot read a raw string with \" in it.
        const nlohmann::json less = {{"name", "a"}, {"feature", "d_ba_rf"}, {"threshold", 1.0}};
        const nlohmann::json greater = {{"name", "b"},
                                        {"feature", "d_ra_bf"},
                                        {"threshold", 2.0},
                                        {"comparison", ">"},
                                        {"description", "red is \"far\""}};
        nlohmann::json experiment = {{"environment", {{"map", "m.txt"}}}};
        experiment["predicates"] = {less, greater};
        const std::string text = experiment.dump();
        gui::ExperimentPanel panel;
        panel.setExperiment(parseExperiment(text, "exp.json"), "exp.json");
        QStringList captions;
        for (const auto* label : panel.findChildren<QLabel*>())
            captions << label->text();
        QVERIFY2(captions.contains("a: d_ba_rf <"), qPrintable(captions.join('|')));
        QVERIFY2(captions.contains("b: d_ra_bf >"), qPrintable(captions.join('|')));
        auto* box = panel.findChild<QDoubleSpinBox*>("predicates[1].threshold");
        QVERIFY(box);
        box->setValue(2.5);
        const auto edited = parseExperiment(text, "exp.json", panel.overrides());
        QCOMPARE(edited.predicates[1].threshold, 2.5);
        QVERIFY(edited.predicates[1].comparison == logic::Comparison::Greater);
        QCOMPARE(edited.predicates[1].description, std::string("red is \"far\""));
        QVERIFY(edited.predicates[0].comparison == logic::Comparison::Less);
    }

    // Every field of the file the form does not show is in the panel's tree, edited as JSON,
    // validated by the reader with its own message next to the field.
    void experimentPanelEditsEveryOtherField()
    {
        const Experiment loaded = loadExperiment(kExperiment.toStdString(), {});
        gui::ExperimentPanel panel;
        panel.setExperiment(loaded, kExperiment);
        QVERIFY(panel.overrides().empty());
        auto* tree = panel.findChild<QTreeWidget*>("otherSettings");
        QVERIFY(tree);
        const auto item = [&](const QString& path) -> QTreeWidgetItem* {
            for (auto* i : tree->findItems("*", Qt::MatchWildcard | Qt::MatchRecursive))
                if (i->toolTip(0) == path)
                    return i;
            return nullptr;
        };
        // Fields the form edits are not repeated; the others are all there.
        QVERIFY(!item("learner.gamma") && !item("search.strategy"));
        for (const char* path :
             {"evaluation.samples", "learner.max_replicates", "search.racing_rounds",
              "search.start_distribution", "reward.kind", "learner.ppo.hidden", "environment.type"})
            QVERIFY2(item(path), path);
        item("learner.max_replicates")->setText(1, "0");
        try {
            (void)loadExperiment(kExperiment.toStdString(), panel.overrides());
            QFAIL("max_replicates 0 was accepted");
        } catch (const InputError& e) {
            panel.showError(QString::fromUtf8(e.what()));
        }
        QCOMPARE(panel.errorFor("learner.max_replicates"), QString("value 0 is outside [1, 100]"));
        item("learner.max_replicates")->setText(1, "5");
        item("search.start_distribution")->setText(1, "classes"); // a string, typed as text
        item("learner.ppo.hidden")->setText(1, "[32, 32]");
        const Experiment edited = loadExperiment(kExperiment.toStdString(), panel.overrides());
        QCOMPARE(edited.learner.maxReplicates, 5);
        QVERIFY(edited.search.startDistribution == StartDistribution::Classes);
        QCOMPARE(edited.learner.ppo.hidden, (std::vector<int>{32, 32}));
        // Typed editors: true/false fields are check boxes, number fields take only numbers.
        QTreeWidgetItem* flag = nullptr;
        for (auto* i : tree->findItems("*", Qt::MatchWildcard | Qt::MatchRecursive))
            if (!flag && i->data(1, Qt::CheckStateRole).isValid())
                flag = i;
        QVERIFY(flag);
        const bool wasOn = flag->checkState(1) == Qt::Checked;
        flag->setCheckState(1, wasOn ? Qt::Unchecked : Qt::Checked);
        const std::string flagSetting =
            flag->toolTip(0).toStdString() + "=" + (wasOn ? "false" : "true");
        const auto typed = panel.overrides();
        QVERIFY2(std::find(typed.begin(), typed.end(), flagSetting) != typed.end(),
                 flagSetting.c_str());
        (void)loadExperiment(kExperiment.toStdString(), typed); // the reader takes it
        auto* delegate = tree->itemDelegateForColumn(1);
        QVERIFY(delegate);
        const auto editorFor = [&](const QString& path) {
            const QModelIndex index = tree->indexFromItem(item(path), 1);
            auto* editor = qobject_cast<QLineEdit*>(
                delegate->createEditor(tree->viewport(), QStyleOptionViewItem(), index));
            return std::unique_ptr<QLineEdit>(editor);
        };
        const auto samples = editorFor("evaluation.samples"); // an integer
        QVERIFY(samples && samples->validator());
        int at = 0;
        QString text = "12.5";
        QVERIFY(samples->validator()->validate(text, at) != QValidator::Acceptable);
        text = "300";
        QCOMPARE(samples->validator()->validate(text, at), QValidator::Acceptable);
        const auto kind = editorFor("reward.kind"); // text
        QVERIFY(kind && !kind->validator());
        // The strategy has its own field.
        auto* strategy = panel.findChild<QComboBox*>("search.strategy");
        QVERIFY(strategy);
        strategy->setCurrentText("exhaustive");
        QVERIFY(loadExperiment(kExperiment.toStdString(), panel.overrides()).search.strategy ==
                SearchStrategy::Exhaustive);
    }

    void layoutRoundTrips()
    {
        QStringList hidden;
        QString floating;
        QByteArray statesSplit;
        {
            gui::MainWindow w;
            w.show();
            auto docks = w.findChildren<QDockWidget*>();
            QCOMPARE(docks.size(), 6);
            docks[1]->hide();
            docks[2]->setFloating(true);
            floating = docks[2]->objectName();
            w.setDarkPalette(true);
            // View options: filters, sort orders, splitters.
            w.findChild<QComboBox*>("filter.verdict")->setCurrentIndex(2);
            w.findChild<QLineEdit*>("filter.results")->setText("psi_ba_rf");
            auto tables = w.findChildren<QTableView*>();
            for (auto* t : tables)
                if (t->isSortingEnabled())
                    t->sortByColumn(2, Qt::DescendingOrder);
            auto* split = w.findChild<QSplitter*>("split.states");
            QVERIFY(split);
            split->setSizes({100, 700});
            statesSplit = split->saveState();
            w.close();
            hidden << docks[1]->objectName();
        }
        gui::MainWindow again;
        again.show();
        QCoreApplication::processEvents();
        QVERIFY(again.darkPalette());
        QVERIFY(again.findChild<QDockWidget*>(floating)->isFloating());
        QCOMPARE(again.findChild<QComboBox*>("filter.verdict")->currentIndex(), 2);
        QCOMPARE(again.findChild<QLineEdit*>("filter.results")->text(), QString("psi_ba_rf"));
        for (auto* t : again.findChildren<QTableView*>())
            if (t->isSortingEnabled()) {
                QCOMPARE(t->horizontalHeader()->sortIndicatorSection(), 2);
                QCOMPARE(t->horizontalHeader()->sortIndicatorOrder(), Qt::DescendingOrder);
            }
        QCOMPARE(again.findChild<QSplitter*>("split.states")->saveState(), statesSplit);
        for (auto* dock : again.findChildren<QDockWidget*>())
            if (hidden.contains(dock->objectName()))
                QVERIFY(dock->isHidden());
        again.resetLayout();
        for (auto* dock : again.findChildren<QDockWidget*>())
            QVERIFY(!dock->isHidden());
        again.setDarkPalette(false);
        again.findChild<QComboBox*>("filter.verdict")->setCurrentIndex(0);
        again.findChild<QLineEdit*>("filter.results")->clear();
        again.close();
    }

    // `ltlens --screenshot` renders the window to a PNG of the requested size, with the selection
    // made; a bad selection exits 2 with one line; the user's settings are left alone.
    void screenshotCommand()
    {
        QTemporaryDir dir;
        // The GUI's own settings, in a private config folder: a screenshot must not change them.
        const QString userSettings = dir.filePath("config/ltlens/ltlens.conf");
        {
            QSettings user(userSettings, QSettings::IniFormat);
            user.setValue("view/dark", true);
            user.setValue("view/marker", 42);
            user.setValue("window/state", QByteArray("saved layout"));
        }
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("XDG_CONFIG_HOME", dir.filePath("config"));
        env.insert("QT_QPA_PLATFORM", "offscreen");
        p.setProcessEnvironment(env);
        p.start(LTLENS_GUI_PATH, {kExperiment, "--select", "F(psi_ba_rf) & G(!psi_ba_ra)", "--size",
                                  "900x600", "--screenshot", dir.filePath("shot.png")});
        QVERIFY(p.waitForFinished(ltlens::testing::scaledMs(120000)));
        QCOMPARE(p.exitCode(), 0);
        const QImage shot(dir.filePath("shot.png"));
        QCOMPARE(shot.size(), QSize(900, 600));
        p.start(LTLENS_GUI_PATH, {kExperiment, "--select", "F(psi_nope) & G(psi_ba_ra)",
                                  "--screenshot", dir.filePath("bad.png")});
        QVERIFY(p.waitForFinished(ltlens::testing::scaledMs(120000)));
        QCOMPARE(p.exitCode(), 2);
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(err.contains("ltlens: ") && err.contains("unknown predicate"), qPrintable(err));
        QVERIFY(!QFile::exists(dir.filePath("bad.png")));
        // An unknown panel, and a screenshot that cannot be written.
        p.start(LTLENS_GUI_PATH,
                {kExperiment, "--raise", "nowhere", "--screenshot", dir.filePath("raise.png")});
        QVERIFY(p.waitForFinished(ltlens::testing::scaledMs(120000)));
        QCOMPARE(p.exitCode(), 2);
        // The last line: Qt's offscreen plugin may warn before it.
        const auto lastLine = [&] {
            return QString::fromUtf8(p.readAllStandardError()).trimmed().split('\n').last();
        };
        QCOMPARE(lastLine(), QString("ltlens: no panel 'nowhere'"));
        const QString unwritable = dir.filePath("missing/shot.png");
        p.start(LTLENS_GUI_PATH, {kExperiment, "--screenshot", unwritable});
        QVERIFY(p.waitForFinished(ltlens::testing::scaledMs(120000)));
        QCOMPARE(p.exitCode(), 2);
        QCOMPARE(lastLine(), "ltlens: cannot write " + unwritable);
        QSettings user(userSettings, QSettings::IniFormat);
        QCOMPARE(user.value("view/marker").toInt(), 42);
        QCOMPARE(user.value("view/dark").toBool(), true);
        QCOMPARE(user.value("window/state").toByteArray(), QByteArray("saved layout"));
    }

    void badFileKeepsTheSession()
    {
        gui::MainWindow w;
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QTemporaryDir dir;
        QFile f(dir.filePath("broken.json"));
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("{ not json");
        f.close();
        w.openExperiment(f.fileName(), false);
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QVERIFY(w.lastError().contains("invalid JSON"));
        QCOMPARE(w.findChild<widgets::LatticeView*>()->nodeCount(), 1408);
        QVERIFY(w.windowTitle().contains("ctf-paper"));
        QVERIFY(!w.openResults(f.fileName(), false));
        QVERIFY(!w.openPolicy(dir.filePath("missing.pt"), false));
        QVERIFY(w.windowTitle().contains("ctf-paper"));
        // A damaged run store is refused, left as it is, and the open experiment stays.
        QFile bad(dir.filePath("bad.db"));
        QVERIFY(bad.open(QIODevice::WriteOnly));
        bad.write(QByteArray(4096, 'q'));
        bad.close();
        QVERIFY(!w.openStore(bad.fileName(), false));
        QVERIFY(w.lastError().contains("not a readable ltlens run store"));
        QVERIFY(!w.controller()->runStore());
        QVERIFY(w.windowTitle().contains("ctf-paper"));
        QCOMPARE(QFileInfo(bad.fileName()).size(), qint64(4096));
    }

    // A TorchScript policy whose code prints (outside the allow-list) needs the user's consent:
    // without a user to ask it is refused and the session stays; with Yes it loads.
    void untrustedPolicyIsRefusedWithoutConfirmation()
    {
        QTemporaryDir dir;
        const QString printer = dir.filePath("printer.pt");
        // TorchScript compiles from source, so the script is a file, not `python3 -c`.
        QFile script(dir.filePath("make.py"));
        QVERIFY(script.open(QIODevice::WriteOnly));
        script.write("import sys, torch\n"
                     "class P(torch.nn.Module):\n"
                     "    ltlens_env: str\n    obs_dim: int\n    action_kind: str\n"
                     "    action_dim: int\n    squash: bool\n"
                     "    def __init__(self):\n        super().__init__()\n"
                     "        self.ltlens_env, self.obs_dim, self.action_kind = 'ctf', 5, "
                     "'discrete'\n        self.action_dim, self.squash = 5, False\n"
                     "    def forward(self, obs: torch.Tensor) -> torch.Tensor:\n"
                     "        print('hello')\n        return torch.zeros(obs.size(0), 5)\n"
                     "torch.jit.save(torch.jit.script(P()), sys.argv[1])\n");
        script.close();
        QProcess python;
        python.start("/usr/bin/python3", {script.fileName(), printer});
        QVERIFY(python.waitForFinished(ltlens::testing::scaledMs(60000)));
        QVERIFY2(python.exitCode() == 0, python.readAllStandardError().constData());

        gui::MainWindow w;
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QVERIFY(w.openPolicy(printer, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QVERIFY2(w.lastError().contains("forward uses prim::Print"), qPrintable(w.lastError()));
        QVERIFY(w.windowTitle().contains("ctf-paper"));
        QVERIFY(w.controller()->setup()->targetDescription.find("printer.pt") == std::string::npos);

        // Asked, the user says Yes: the file's contents are trusted and the policy loads.
        bool asked = false;
        QTimer::singleShot(0, &w, [&] {
            const auto poll = std::make_shared<QTimer>();
            poll->setInterval(20);
            QObject::connect(poll.get(), &QTimer::timeout, &w, [&, poll] {
                for (QWidget* top : QApplication::topLevelWidgets())
                    if (auto* box = qobject_cast<QMessageBox*>(top); box && box->isVisible()) {
                        asked = box->text().contains("prim::Print");
                        box->button(QMessageBox::Yes)->click();
                        poll->stop();
                    }
            });
            poll->start();
        });
        QVERIFY(w.openPolicy(printer, true));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QVERIFY(asked);
        QVERIFY2(w.controller()->setup()->targetDescription.find("printer.pt") != std::string::npos,
                 w.controller()->setup()->targetDescription.c_str());
    }

    // The simulator environments, built in and plugins (small budgets): the states table lists
    // states sampled from target rollouts, the distribution view draws Gaussians (box actions)
    // or bars (discrete ones), and the scene is the environment's own.
    void showsSampledStatesAndGaussians_data()
    {
        QTest::addColumn<QString>("experiment"); // relative to the source folder
        QTest::addColumn<QString>("plugin");     // the plugin to use instead of the file's
        QTest::addColumn<int>("classes");
        QTest::addColumn<bool>("discrete");
        QTest::addColumn<QString>("target");
        QTest::addColumn<QString>("candidate");
        QTest::addColumn<QString>("caption");
        QTest::addColumn<QString>("sceneFeature");
        QTest::addColumn<double>("sceneWidth");
        QTest::addColumn<QStringList>("statesColumns"); // of the exported states, after the six
        QTest::newRow("parking") << "resources/experiments/parking_paper.json"
                                 << "" << 96 << false << "F(psi_g) & G(!psi_o & !psi_w)"
                                 << "F(psi_g) & G(!psi_w)"
                                 << "ego ("
                                 << "d_ego_goal" << 71.0
                                 << QStringList{"rho psi_g",
                                                "rho psi_o",
                                                "rho psi_w",
                                                "target mean acceleration",
                                                "target mean steering",
                                                "target log_std acceleration",
                                                "target log_std steering",
                                                "candidate mean acceleration",
                                                "candidate mean steering",
                                                "candidate log_std acceleration",
                                                "candidate log_std steering"};
        QTest::newRow("navigation") << "resources/experiments/navigation_ltl.json"
                                    << "" << 96 << false << "F(psi_gl) & G(!psi_hz & !psi_vs)"
                                    << "F(psi_gl) & G(!psi_hz)"
                                    << "robot ("
                                    << "d_robot_goal" << 3.2
                                    << QStringList{"rho psi_gl",
                                                   "rho psi_hz",
                                                   "rho psi_vs",
                                                   "target mean left wheel",
                                                   "target mean right wheel",
                                                   "target log_std left wheel",
                                                   "target log_std right wheel",
                                                   "candidate mean left wheel",
                                                   "candidate mean right wheel",
                                                   "candidate log_std left wheel",
                                                   "candidate log_std right wheel"};
        QTest::newRow("point-mass plugin")
            << "examples/environments/point_mass/point_mass.json" << LTLENS_TEST_POINT_MASS << 640
            << false << "F(psi_goal) & G(!psi_obs)"
            << "F(psi_goal) & G(!psi_wall)"
            << "mass ("
            << "goal" << 2.0
            << QStringList{"rho psi_goal",
                           "rho psi_obs",
                           "rho psi_slow",
                           "rho psi_wall",
                           "target mean push x",
                           "target mean push y",
                           "target log_std push x",
                           "target log_std push y",
                           "candidate mean push x",
                           "candidate mean push y",
                           "candidate log_std push x",
                           "candidate log_std push y"};
        QTest::newRow("key-door plugin")
            << "examples/environments/key_door/key_door.json" << LTLENS_TEST_KEY_DOOR << 640 << true
            << "F(psi_goal) & G(!psi_lava)"
            << "F(psi_goal) & G(!psi_door)"
            << "cell ("
            << "keys" << 9.0
            << QStringList{"rho psi_goal", "rho psi_lava",    "rho psi_key",    "rho psi_door",
                           "target up",    "target right",    "target down",    "target left",
                           "candidate up", "candidate right", "candidate down", "candidate left"};
    }

    void showsSampledStatesAndGaussians()
    {
        QFETCH(QString, experiment);
        QFETCH(QString, plugin);
        QFETCH(int, classes);
        QFETCH(bool, discrete);
        QFETCH(QString, target);
        QFETCH(QString, candidate);
        QFETCH(QString, caption);
        QFETCH(QString, sceneFeature);
        QFETCH(double, sceneWidth);
        QFETCH(QStringList, statesColumns);
        QTemporaryDir dir;
        QFile in(LTLENS_SOURCE_DIR "/" + experiment);
        QVERIFY(in.open(QIODevice::ReadOnly));
        auto j = nlohmann::json::parse(in.readAll().toStdString());
        if (!plugin.isEmpty())
            j["environment"]["plugin"] = plugin.toStdString();
        j["learner"]["ppo"]["steps"] = 2048;
        j["learner"]["ppo"]["envs"] = 4;
        j["learner"]["ppo"]["epochs"] = 2;
        j["learner"]["ppo"]["minibatch"] = 512;
        j["learner"]["ppo"]["replicates"] = 1;
        j["evaluation"]["samples"] = 200;
        j["evaluation"]["episodes"] = 8;
        // A small target trained on opening, not the shipped one.
        j["target"] = {{"spec", target.toStdString()}};
        const QString file = dir.filePath(QFileInfo(experiment).fileName());
        QVERIFY(writeJson(file, j));

        gui::MainWindow w;
        QVERIFY(w.openExperiment(file, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(120000)));
        QVERIFY2(w.controller()->isReady(), qPrintable(w.lastError()));
        QCOMPARE(w.findChild<widgets::LatticeView*>()->nodeCount(), classes);
        // Box actions: no bars before a state is shown.
        QCOMPARE(w.findChild<widgets::DistributionView*>()->showsBars(), discrete);
        // Opening selects the target spec; select another and wait for its breakdown.
        w.selectCandidate(logic::parseExplanation(candidate.toStdString(),
                                                  w.controller()->experiment().predicates));
        auto* table = w.findChild<widgets::StatesTableModel*>();
        QVERIFY(waitFor([&] { return table->rowCount() > 0; }, ltlens::testing::scaledMs(120000)));
        QVERIFY(table->data(table->index(0, 0), Qt::DisplayRole).toString().startsWith(caption));
        // The training behind the breakdown scored the candidate: the score is kept and shown.
        const auto chosen = logic::parseExplanation(candidate.toStdString(),
                                                    w.controller()->experiment().predicates);
        const auto kept = w.controller()->evaluation(logic::canonicalKey(chosen));
        QVERIFY(kept.has_value());
        QCOMPARE(kept->evaluatedStates, table->rowCount());
        auto* inspector = w.findChild<widgets::InspectorWidget*>();
        QVERIFY(waitFor(
            [&] {
                for (auto* label : inspector->findChildren<QLabel*>())
                    if (label->text().contains(QString::number(kept->wkl, 'e', 3)))
                        return true;
                return false;
            },
            5000));
        QVERIFY(w.findChild<QLabel*>("statesCaption")
                    ->text()
                    .contains(QString("%1 evaluated states").arg(table->rowCount())));
        auto* distribution = w.findChild<widgets::DistributionView*>();
        QCOMPARE(distribution->showsGaussians(), !discrete);
        QCOMPARE(distribution->showsBars(), discrete);
        auto* scene = w.findChild<widgets::SceneView*>();
        QVERIFY(QString::fromStdString(scene->scene().caption).contains(sceneFeature));
        QCOMPARE(scene->scene().width, sceneWidth);

        // The exported states: the sampled states' captions, robustness and Gaussians.
        QVERIFY2(w.exportStates(dir.filePath("states.csv")), qPrintable(w.lastError()));
        const auto rows = readCsv(dir.filePath("states.csv"));
        QCOMPARE(rows.size(), table->rowCount() + 1);
        QCOMPARE(rows[0].mid(6), statesColumns);
        QVERIFY2(rows[1][2].startsWith(caption), qPrintable(rows[1][2]));
        for (int r = 1; r < rows.size(); ++r) {
            QCOMPARE(rows[r].size(), rows[0].size());
            // Sampled states are pending states of the target spec: its goal predicate (the
            // first) does not hold there.
            QVERIFY2(rows[r][6].toDouble() <= 0.0, qPrintable(rows[r].join(",")));
        }
    }

    // An RL candidate's breakdown is a whole training: choosing another candidate cancels the
    // one still running, and the table never shows states under another candidate's name.
    void aNewSelectionCancelsTheRunningBreakdown()
    {
        QTemporaryDir dir;
        // The full training budget, so that every breakdown runs long enough to be superseded.
        const QString file = dir.filePath("navigation.json");
        QVERIFY(writeJson(file, smallNavigationExperiment()));

        gui::MainWindow w;
        QVERIFY(w.openExperiment(file, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(120000)));
        auto* c = w.controller();
        QVERIFY2(c->isReady(), qPrintable(w.lastError()));
        // Opening selected the target spec and started its breakdown.
        QVERIFY(waitFor([&] { return c->breakdownsInFlight() == 1; }, 10000));
        const auto& predicates = c->experiment().predicates;
        const auto first = logic::parseExplanation("F(psi_gl) & G(!psi_hz)", predicates);
        const auto second = logic::parseExplanation("F(psi_gl & !psi_vs) & G(!psi_hz)", predicates);
        w.selectCandidate(first);
        w.selectCandidate(second);
        w.selectCandidate(second); // already being computed: not started again
        QVERIFY(c->breakdownsInFlight() <= 3);
        // The two superseded trainings stop within one rollout; the last one goes on.
        QVERIFY(waitFor([&] { return c->breakdownsInFlight() == 1; }, 30000));
        auto* caption = w.findChild<QLabel*>("statesCaption");
        QVERIFY(caption);
        QVERIFY2(caption->text().contains("computing"), qPrintable(caption->text()));
        QVERIFY2(caption->text().contains(
                     QString::fromStdString(logic::canonicalString(second, predicates.names()))),
                 qPrintable(caption->text()));
        QCOMPARE(w.findChild<widgets::StatesTableModel*>()->rowCount(), 0);
        // It is a training (a minute or more), not a refusal that ended at once.
        QTest::qWait(1000);
        QCOMPARE(c->breakdownsInFlight(), 1);
        QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
        // Cancel stops it and says so; selecting the candidate again starts it again.
        w.cancelRun();
        QVERIFY(waitFor([&] { return c->breakdownsInFlight() == 0; }, 30000));
        QVERIFY2(caption->text().contains("cancelled"), qPrintable(caption->text()));
        w.selectCandidate(second);
        QCOMPARE(c->breakdownsInFlight(), 1);
        QVERIFY(caption->text().contains("computing"));
        // Closing the window stops this one as well (the destructor joins).
    }

    // An RL candidate evaluated on demand shows its training in its job row while it runs, and
    // the row ends at the training's total steps.
    void aTrainingShowsItsProgressInTheJobsPanel()
    {
        QTemporaryDir dir;
        auto j = smallNavigationExperiment();
        // 16 PPO updates of 4 x 256 steps: a few seconds, several reports.
        j["learner"]["ppo"].update({{"steps", 16384},
                                    {"envs", 4},
                                    {"rollout_steps", 256},
                                    {"minibatch", 512},
                                    {"epochs", 2}});
        const QString file = dir.filePath("navigation.json");
        QVERIFY(writeJson(file, j));

        gui::MainWindow w;
        QVERIFY(w.openExperiment(file, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(120000)));
        auto* c = w.controller();
        QVERIFY2(c->isReady(), qPrintable(w.lastError()));
        QSignalSpy reports(c, &gui::SearchController::jobTrainingProgressed);
        auto* jobs = w.findChild<widgets::JobsPanel*>();
        QVERIFY(jobs);
        // As the inspector's Evaluate button asks.
        auto* inspector = w.findChild<widgets::InspectorWidget*>();
        QVERIFY(inspector);
        emit inspector->evaluateRequested(
            logic::parseExplanation("F(psi_gl) & G(!psi_hz)", c->experiment().predicates));
        QCOMPARE(jobs->model()->rowCount(), 1);
        const widgets::JobsModel::Job* job = jobs->model()->at(0);
        QVERIFY(job->onDemand);
        // Paused at its first report, the training holds: no step more until resumed, then its
        // curve grows to the end.
        QVERIFY(
            waitFor([&] { return job->training.has_value(); }, ltlens::testing::scaledMs(120000)));
        c->setPaused(true);
        QTest::qWait(400); // reports already posted arrive
        const std::int64_t pausedAt = job->training->steps;
        const size_t curveAtPause = job->liveCurve.size();
        QTest::qWait(1000);
        QCOMPARE(job->training->steps, pausedAt);
        QCOMPARE(job->state, widgets::JobsModel::State::Running);
        QVERIFY(pausedAt < 16384);
        c->setPaused(false);
        QVERIFY(waitFor([&] { return job->state == widgets::JobsModel::State::Done; },
                        ltlens::testing::scaledMs(120000)));
        QVERIFY(job->liveCurve.size() > curveAtPause);
        QVERIFY(reports.count() >= 1);
        QVERIFY(job->training);
        QCOMPARE(job->training->steps, std::int64_t(16384)); // the last point always arrives
        QCOMPARE(job->training->totalSteps, std::int64_t(16384));
        QVERIFY(!job->liveCurve.empty());
    }

    // Run > Train target: soft value iteration and PPO targets are trained and written, the
    // curve drawn (PPO's while it trains), and the file opens as the target; bad fields are
    // refused with the reason and start nothing.
    void trainTargetTrainsDrawsAndOpens()
    {
        gui::MainWindow w;
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        gui::TrainTargetDialog* dialog = w.openTrainTarget();
        QVERIFY(dialog);
        QTemporaryDir dir;
        const QString file = dir.filePath("target.ltp");

        dialog->setSpec("F(psi_nope) & G(psi_ba_ra)");
        dialog->setOutput(file);
        QVERIFY(!dialog->start());
        QVERIFY2(dialog->status().contains("unknown predicate 'psi_nope'"),
                 qPrintable(dialog->status()));
        dialog->setSpec("F(psi_ba_rf) & G(!psi_ba_ra)");
        dialog->setOutput(dir.filePath("missing/target.ltp"));
        QVERIFY(!dialog->start());
        QVERIFY2(dialog->status().contains("cannot write"), qPrintable(dialog->status()));
        QVERIFY(!dialog->isTraining());

        dialog->setOutput(file);
        dialog->setLearner("soft-vi");
        QVERIFY(dialog->start());
        QVERIFY(waitFor([&] { return !dialog->isTraining(); }, ltlens::testing::scaledMs(60000)));
        QVERIFY2(dialog->status().startsWith("Trained F(psi_ba_rf) & G(!psi_ba_ra)"),
                 qPrintable(dialog->status()));
        QVERIFY(dialog->status().contains("(exact)"));
        QVERIFY(QFileInfo(file).size() > 0);
        QVERIFY(dialog->curvePoints() > 10); // one point per sweep

        // A short PPO training reports while it runs.
        const QString ppoFile = dir.filePath("ppo.ltp");
        dialog->setOutput(ppoFile);
        dialog->setLearner("ppo");
        dialog->setSteps(8192);
        QVERIFY(dialog->start());
        QVERIFY(dialog->isTraining());
        QVERIFY(waitFor([&] { return !dialog->isTraining(); }, ltlens::testing::scaledMs(120000)));
        QVERIFY(dialog->progressReports() > 0); // shown while it trained (the last one always)
        QVERIFY2(dialog->status().startsWith("Trained"), qPrintable(dialog->status()));
        QVERIFY(QFileInfo(ppoFile).size() > 0);

        // Open as target policy: the run's target is now that file.
        QSignalSpy loaded(w.controller(), &gui::SearchController::experimentLoaded);
        emit dialog->openAsTarget(dialog->writtenFile());
        QVERIFY(waitFor([&] { return loaded.count() > 0; }, ltlens::testing::scaledMs(60000)));
        QVERIFY(w.controller()->policyOverride().has_value());
        QCOMPARE(QString::fromStdString(w.controller()->policyOverride()->string()), ppoFile);
    }

    // Run > Screen ranks every class by lift in a dialog, the CLI's order; a row selects its
    // candidate.
    void screenRanksEveryClassByFidelity()
    {
        gui::MainWindow w;
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        w.startScreen();
        gui::ScreenDialog* dialog = nullptr;
        QVERIFY(waitFor([&] { return (dialog = w.findChild<gui::ScreenDialog*>("screen")); },
                        ltlens::testing::scaledMs(60000)));
        auto* table = dialog->table();
        QCOMPARE(table->rowCount(), w.controller()->space()->classCount());
        for (int r = 1; r < table->rowCount(); ++r)
            QVERIFY(table->item(r - 1, 1)->data(Qt::UserRole).toDouble() >=
                    table->item(r, 1)->data(Qt::UserRole).toDouble());
        std::vector<logic::Explanation> chosen;
        connect(dialog, &gui::ScreenDialog::candidateChosen, this,
                [&](const logic::Explanation& e) { chosen.push_back(e); });
        table->sortItems(4); // by literals: the row keeps its own formula
        emit table->cellDoubleClicked(0, 1);
        QCOMPARE(chosen.size(), size_t(1));
        QCOMPARE(QString::fromStdString(logic::canonicalString(
                     chosen.front(), w.controller()->experiment().predicates.names())),
                 table->item(0, 5)->text());
    }

    // What the explorer refuses, and why, without losing what is open.
    // A target that cannot rank candidates is said so in the status bar; the experiment opens.
    void uniformTargetIsShownInTheStatusBar()
    {
        gui::MainWindow w;
        QSignalSpy loaded(w.controller(), &gui::SearchController::experimentLoaded);
        w.controller()->loadExperiment(
            kExperiment, {},
            {"target={\"spec\": \"F(psi_ba_rf) & G(!psi_ba_ra)\"}", "learner.temperature=1000000"});
        QVERIFY(waitFor([&] { return loaded.count() > 0; }, 120000));
        QVERIFY(w.controller()->setup()->uniformTarget);
        QVERIFY2(w.statusBar()->currentMessage().contains(
                     "warning: the target policy is uniform in (nearly) every state"),
                 qPrintable(w.statusBar()->currentMessage()));
    }

    void refusalsSayWhyAndKeepTheSession()
    {
        QTemporaryDir dir;
        gui::MainWindow w;
        QVERIFY(!w.openPolicy(dir.filePath("p.pt"), false));
        QCOMPARE(w.lastError(),
                 QString("A policy is explained within an experiment; open one first."));
        QVERIFY(!w.showStoredRun(1, false));
        QCOMPARE(w.lastError(), QString("Open a run store first."));
        const QString missing = dir.filePath("missing.json");
        QVERIFY(!w.openExperiment(missing, false));
        QCOMPARE(w.lastError(), missing + ": cannot open the file");
        // A FIFO would block the window in open(); a folder is no experiment.
        const QString fifo = dir.filePath("exp.fifo");
        QCOMPARE(::mkfifo(fifo.toLocal8Bit().constData(), 0600), 0);
        QVERIFY(!w.openExperiment(fifo, false));
        QCOMPARE(w.lastError(), fifo + ": not a regular file (a FIFO)");
        QVERIFY(!w.openExperiment(dir.path(), false));
        QCOMPARE(w.lastError(), dir.path() + ": not a regular file (a folder)");
        const QString noStore = dir.filePath("missing.db");
        QVERIFY(!w.openStore(noStore, false));
        QCOMPARE(w.lastError(), noStore + ": no such run store");
        QVERIFY(!QFile::exists(noStore));

        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        const QString unwritable = dir.filePath("missing/x.json");
        QVERIFY(!w.saveExperimentAs(unwritable));
        QVERIFY2(w.lastError().startsWith(unwritable + ": cannot write ("),
                 qPrintable(w.lastError()));
        const QString saved = dir.filePath("saved.json");
        QVERIFY2(w.saveExperimentAs(saved, {"learner.temperature=0.01"}),
                 qPrintable(w.lastError()));
        QCOMPARE(loadExperiment(saved.toStdString()).learner.temperature, 0.01);
        // Every setting of the panel, the tree's included, comes back from the saved file.
        auto* panel = w.findChild<gui::ExperimentPanel*>();
        auto* others = panel->findChild<QTreeWidget*>("otherSettings");
        bool toggled = false;
        for (auto* i : others->findItems("*", Qt::MatchWildcard | Qt::MatchRecursive)) {
            if (i->toolTip(0) == "evaluation.samples")
                i->setText(1, "1234");
            if (i->toolTip(0) == "learner.max_replicates")
                i->setText(1, "4");
            if (!toggled && i->data(1, Qt::CheckStateRole).isValid() &&
                i->toolTip(0).startsWith("learner.")) {
                i->setCheckState(1, i->checkState(1) == Qt::Checked ? Qt::Unchecked : Qt::Checked);
                toggled = true;
            }
        }
        QVERIFY(toggled);
        const auto edits = panel->overrides();
        QVERIFY(edits.size() >= 3);
        const QString savedAll = dir.filePath("saved-all.json");
        QVERIFY2(w.saveExperimentAs(savedAll, edits), qPrintable(w.lastError()));
        const auto fromFile = toCompleteJson(loadExperiment(savedAll.toStdString()));
        const auto fromPanel = toCompleteJson(loadExperiment(kExperiment.toStdString(), edits));
        for (const char* section : {"learner", "evaluation", "search", "reward"}) {
            const auto diff = nlohmann::json::diff(fromPanel.at(section), fromFile.at(section));
            QVERIFY2(diff.empty(), (std::string(section) + ": " + diff.dump()).c_str());
        }
        QCOMPARE(fromFile.at("evaluation").at("samples").get<int>(), 1234);
        QVERIFY(!w.exportTable(dir.filePath("missing/table.md")));
        QVERIFY2(w.lastError().startsWith(dir.filePath("missing/table.md") + ": cannot write ("),
                 qPrintable(w.lastError()));

        // While a run is going, nothing else is opened; the run goes on.
        QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
        w.controller()->startExhaustive();
        QVERIFY(w.controller()->isBusy());
        QVERIFY(!w.openExperiment(kExperiment, false));
        QCOMPARE(w.lastError(), QString("A run is in progress; cancel it first."));
        QVERIFY(!w.openStore(dir.filePath("new.db"), false, 0, true));
        QCOMPARE(w.lastError(), QString("A run is in progress; cancel it first."));
        QVERIFY(!QFile::exists(dir.filePath("new.db")));
        // A load that finishes while the run is going is refused by the controller.
        QSignalSpy loadFailed(w.controller(), &gui::SearchController::loadFailed);
        w.controller()->loadExperiment(kExperiment);
        QVERIFY(waitFor([&] { return loadFailed.count() == 1 || finished.count() == 1; }, 60000));
        if (loadFailed.count() == 1)
            QCOMPARE(loadFailed.front().at(0).toString(),
                     QString("A run is in progress; cancel it before opening another experiment."));
        else
            QSKIP("the exhaustive run finished before the experiment had loaded");
        QVERIFY(w.controller()->isBusy());
        w.cancelRun();
        QVERIFY(waitFor([&] { return finished.count() == 1; }, 60000));
        QVERIFY(w.windowTitle().contains("ctf-paper"));
    }

    // A store nobody may write (as root: made immutable with chattr, since permissions do not
    // stop root) opens read-only: its runs are shown, a new run is not stored, and the file
    // stays byte for byte, without a WAL or shared-memory file.
    void aReadOnlyStoreIsBrowsedWithoutWriting()
    {
        QTemporaryDir dir;
        const QString folder = dir.filePath("ro");
        QVERIFY(QDir().mkpath(folder));
        const QString file = folder + "/runs.db";
        {
            gui::MainWindow w;
            QVERIFY(w.openStore(file, false, 0, true));
            QVERIFY(w.openExperiment(kExperiment, false));
            QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
            QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
            w.controller()->startSearch(1, 3);
            QVERIFY(waitFor([&] { return finished.count() == 1; }, 120000));
        }
        QVERIFY(!QFile::exists(file + "-wal"));
        QFile in(file);
        QVERIFY(in.open(QIODevice::ReadOnly));
        const QByteArray before = in.readAll();
        in.close();
        auto setImmutable = [&](bool on) {
            const QString flag = on ? "+i" : "-i";
            return QProcess::execute("chattr", {flag, file}) == 0 &&
                   QProcess::execute("chattr", {flag, folder}) == 0;
        };
        if (geteuid() == 0) {
            if (!setImmutable(true)) {
                setImmutable(false);
                QSKIP("chattr +i is not permitted here");
            }
        } else {
            QVERIFY(QFile::setPermissions(file, QFile::ReadOwner));
            QVERIFY(QFile::setPermissions(folder, QFile::ReadOwner | QFile::ExeOwner));
        }
        bool opened = false;
        bool shown = false;
        bool readOnlyNoted = false;
        bool ranWithoutStoring = false;
        {
            gui::MainWindow w;
            opened = w.openStore(file, false, 1);
            shown = w.lastError().isEmpty() && w.windowTitle().contains("run 1");
            for (const auto* label : w.findChildren<QLabel*>())
                readOnlyNoted = readOnlyNoted || label->text().contains("(read-only)");
            if (opened && w.openExperiment(kExperiment, false) &&
                w.waitUntilIdle(ltlens::testing::scaledMs(60000))) {
                QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
                w.controller()->startSearch(1, 4);
                ranWithoutStoring = waitFor([&] { return finished.count() == 1; }, 120000) &&
                                    !finished.front().at(0).toBool() &&
                                    w.controller()->runStore()->runs().size() == 1;
            }
        }
        if (geteuid() == 0)
            setImmutable(false);
        else
            QFile::setPermissions(folder, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
        QVERIFY(opened);
        QVERIFY(shown);
        QVERIFY(readOnlyNoted);
        QVERIFY(ranWithoutStoring);
        QVERIFY(in.open(QIODevice::ReadOnly));
        QVERIFY(in.readAll() == before);
        QVERIFY(!QFile::exists(file + "-wal") && !QFile::exists(file + "-shm"));
    }

    // A search started with a store open writes every evaluation and its trace into it; a new
    // window browses that run, and a second search re-uses all of it.
    void aStoreRecordsSearchesAndShowsThemAgain()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("runs.db");
        int evaluated = 0;
        {
            gui::MainWindow w;
            QVERIFY(w.openStore(file, false, 0, true));
            QVERIFY(w.openExperiment(kExperiment, false));
            QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
            QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
            w.controller()->startSearch(2, 3);
            QVERIFY(waitFor([&] { return finished.count() == 1; }, 120000));
            QVERIFY(!finished.front().at(0).toBool());
            evaluated = static_cast<int>(w.controller()->rankedEvaluations().size());
            QVERIFY(evaluated > 10);
            const auto runs = w.controller()->runStore()->runs();
            QCOMPARE(runs.size(), size_t(1));
            QCOMPARE(runs[0].status, store::RunStatus::Finished);
            QCOMPARE(runs[0].evaluations, evaluated);
            QCOMPARE(runs[0].searches, 2);
            // A breakdown computed with a store open is kept in it.
            QSignalSpy breakdowns(w.controller(), &gui::SearchController::breakdownReady);
            const auto best = w.controller()->rankedEvaluations().front();
            w.controller()->requestBreakdown(best.canonical);
            QVERIFY(waitFor([&] { return breakdowns.count() == 1; }, 60000));
            const auto context = store::evaluationContext(w.controller()->experiment());
            const auto kept = w.controller()->runStore()->breakdown(context, best.key);
            QVERIFY(kept);
            QCOMPARE(int(kept->states.size()), best.evaluatedStates);
            // So is an on-demand evaluation, though no run lists it.
            const char* const extra = "F(psi_ra_bf) & G(psi_ba_bt)";
            const auto spec =
                logic::parseExplanation(extra, w.controller()->experiment().predicates);
            const auto extraKey = logic::canonicalKey(spec);
            QVERIFY(!w.controller()->evaluation(extraKey));
            QSignalSpy jobs(w.controller(), &gui::SearchController::jobFinished);
            w.controller()->evaluateSpec(spec);
            QVERIFY(waitFor([&] { return jobs.count() == 1; }, 60000));
            const auto names = w.controller()->experiment().predicates.names();
            QVERIFY(w.controller()->runStore()->evaluations(context, names).count(extraKey));
            QCOMPARE(w.controller()->runStore()->runs()[0].evaluations, evaluated);
        }
        gui::MainWindow w;
        QVERIFY(w.openStore(file, false, 1));
        QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
        QVERIFY(w.windowTitle().contains("run 1"));
        const auto tables = w.findChildren<QTableView*>();
        bool found = false;
        for (auto* t : tables)
            found = found || (t->model() && t->model()->rowCount() == evaluated);
        QVERIFY(found);
        QVERIFY(w.findChild<widgets::SearchTreeView*>()->nodeCount() > 10);
        // The jobs panel lists the stored evaluations with the curves they were stored with.
        auto* jobsPanel = w.findChild<widgets::JobsPanel*>();
        QCOMPARE(jobsPanel->model()->rowCount(), evaluated);
        QCOMPARE(jobsPanel->model()->count(widgets::JobsModel::State::Cached), evaluated);
        QVERIFY(!jobsPanel->model()->at(0)->evaluation->residuals.empty());
        QVERIFY(jobsPanel->showCurveOf(0));
        QVERIFY(!w.showStoredRun(7, false));
        QVERIFY(w.lastError().contains("no run 7"));

        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QSignalSpy computed(w.controller(), &gui::SearchController::evaluationFinished);
        QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
        w.controller()->startSearch(2, 3);
        QVERIFY(waitFor([&] { return finished.count() == 1; }, 120000));
        for (const auto& args : computed)
            QVERIFY2(args.at(2).toBool(), "a stored candidate was computed again");
        QCOMPARE(w.controller()->runStore()->runs().size(), size_t(2));
    }

    // A race's table ranks as its answer is chosen: by the replicates' mean wKL.
    void aRaceRanksByTheReplicateMean()
    {
        const Experiment ex = loadExperiment(kExperiment.toStdString(), {});
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        widgets::ResultsTableModel model;
        model.setNames(ex.predicates.names());
        const std::vector<std::vector<double>> replicates{{0.8, 2.6, 2.6}, {1.3, 1.1, 1.2}};
        for (int k = 0; k < 2; ++k) {
            search::CandidateEvaluation e;
            e.canonical = space.classes()[static_cast<size_t>(k)].canonical;
            e.key = logic::canonicalKey(e.canonical);
            e.spec = logic::toReference(e.canonical, ex.predicates.names());
            e.replicateWkl = replicates[static_cast<size_t>(k)];
            e.replicateEntropy.assign(3, 0.5);
            e.wkl = e.replicateWkl.front();
            e.utility = -e.wkl;
            e.passedFilter = true;
            model.upsert(e);
        }
        QCOMPARE(model.rankOf(model.at(0)->key), 1); // kept wKL 0.8
        model.setRankByReplicateMean(true);
        QCOMPARE(model.rankOf(model.at(0)->key), 2); // mean 2.0 against 1.2
        QCOMPARE(model.rankOf(model.at(1)->key), 1);
    }

    // Two runs of one experiment (search seeds 1 and 2, different wKLs) and one of another
    // target, opened side by side from the store.
    void runsAreComparedSideBySide()
    {
        QTemporaryDir dir;
        const QString file = dir.filePath("cmp.db");
        const Experiment first = loadExperiment(kExperiment.toStdString(), {"search.seed=1"});
        const Experiment second = loadExperiment(kExperiment.toStdString(), {"search.seed=2"});
        const Experiment other = loadExperiment(kExperiment.toStdString(), {"search.seed=3"});
        const logic::ExplanationSpace space(first.spaceOptions(), first.predicates.names());
        {
            store::RunStore st(file.toStdString());
            int n = 0;
            // Run n scores the classes 0..5 with wKL (k + 1) * (n == 2 ? the reverse : 1).
            for (const Experiment* ex : {&first, &second, &other}) {
                ++n;
                store::EvaluationContext ctx{"context" + std::to_string(n), "l",
                                             n == 3 ? "t3" : "t", 0};
                const auto run = st.beginRun(
                    store::newRunResult("search", *ex, std::nullopt,
                                        n == 3 ? "another target" : "a target", space, 2),
                    ctx, "h" + std::to_string(n));
                for (int k = 0; k < 6; ++k) {
                    search::CandidateEvaluation e;
                    e.canonical = space.classes()[static_cast<size_t>(k)].canonical;
                    e.key = logic::canonicalKey(e.canonical);
                    e.spec = logic::toReference(e.canonical, ex->predicates.names());
                    e.wkl = n == 2 ? 6.0 - k : 1.0 + k;
                    e.utility = -e.wkl;
                    e.passedFilter = true;
                    e.learner = "soft-vi";
                    st.addEvaluation(run.id, ctx, e, ex->predicates.names());
                }
                st.finishRun(run.id, store::RunStatus::Finished, 1.0);
            }
        }
        gui::MainWindow w;
        QVERIFY(w.openStore(file, false));
        QVERIFY(!w.compareStoredRuns({1}, false));
        QVERIFY(w.lastError().contains("two or more"));
        QVERIFY(!w.compareStoredRuns({1, 9}, false));
        QVERIFY2(w.lastError().contains("no run 9"), qPrintable(w.lastError()));
        QVERIFY(!w.compareStoredRuns({1, 3}, false));
        QVERIFY2(w.lastError().contains("not of one experiment: the targets differ"),
                 qPrintable(w.lastError()));
        QVERIFY(w.findChildren<gui::RunCompareDialog*>().isEmpty());

        QVERIFY(w.compareStoredRuns({1, 2}, false));
        auto* d = w.findChild<gui::RunCompareDialog*>();
        QVERIFY(d);
        QCOMPARE(d->runsTable()->rowCount(), 2);
        QCOMPARE(d->runsTable()->item(1, 0)->text(), QString("2"));
        QCOMPARE(d->runsTable()->item(1, 6)->text(), QString("search.seed = 2"));
        QCOMPARE(d->runsTable()->item(0, 6)->text(), QString("(the first run)"));
        QVERIFY(d->runsMarkdown().contains("| 2 | "));
        QCOMPARE(d->pairsTable()->rowCount(), 1);
        QCOMPARE(d->pairsTable()->item(0, 1)->text(), QString("6"));
        QCOMPARE(d->pairsTable()->item(0, 2)->text(), QString("-1.000")); // reversed rankings
        QCOMPARE(d->pairsTable()->item(0, 5)->text(), QString("neither"));
        QCOMPARE(d->candidatesTable()->rowCount(), 6);
        // Every candidate has mean wKL 3.5; its spread is |(6 - k) - (1 + k)|.
        for (int row = 0; row < 6; ++row)
            QCOMPARE(d->candidatesTable()->item(row, 3)->data(Qt::UserRole).toDouble(), 3.5);
        bool boldFound = false;
        for (int row = 0; row < 6; ++row)
            boldFound = boldFound || d->candidatesTable()->item(row, 1)->font().bold();
        QVERIFY(boldFound); // run 1's answer is in its own plausible set
        d->close();         // deleted on close
        QTRY_VERIFY(w.findChildren<gui::RunCompareDialog*>().isEmpty());

        QVERIFY(w.compareStoredRuns({1, 3}, false, true));
        auto* forced = w.findChild<gui::RunCompareDialog*>();
        QVERIFY(forced);
        QVERIFY(forced->findChild<QLabel*>("compareWarning"));
    }

    // Cancel stops every job of a running exhaustive run (bench/bench_window measures how fast
    // against the 2 s target).
    // A Python environment that raises mid-search: the run fails with the one line, the error
    // carries the traceback, and the job the line names shows both in its tooltip.
    void aPythonTracebackReachesTheJobsPanel()
    {
        QTemporaryDir dir;
        qputenv("LTLENS_LOG_DIR", dir.filePath("log").toUtf8());
        const QString file = dir.filePath("walk.json");
        nlohmann::json experiment =
            testing::walkExperiment("Walk", {{"fail_when", dir.filePath("fail").toStdString()}});
        experiment["search"] = {{"starts", 4}, {"max_steps", 6}, {"seed", 1}};
        QVERIFY(writeJson(file, experiment));
        gui::MainWindow w;
        QVERIFY(w.openExperiment(file, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QSignalSpy failed(w.controller(), &gui::SearchController::failed);
        QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
        // From now on every step raises, in the search's hosts and in the one that replays the
        // shown states for their captions (which then say why they have none).
        QFile(dir.filePath("fail")).open(QIODevice::WriteOnly);
        w.controller()->startSearch(4, 1);
        QVERIFY(waitFor([&] { return finished.count() == 1; }, 120000));
        // The run's failure (a breakdown the window asked for may fail too, on its own).
        const auto run = std::find_if(failed.begin(), failed.end(), [](const QList<QVariant>& a) {
            return a.at(0).toString().contains("failed on candidate");
        });
        QVERIFY2(run != failed.end(), qPrintable(failed.front().at(0).toString()));
        const QString line = run->at(0).toString();
        const QString details = run->at(1).toString();
        QVERIFY2(line.contains("walk_envs.Walk.step raised ValueError: the step broke at") &&
                     !line.contains('\n'),
                 qPrintable(line));
        QVERIFY2(details.contains("Traceback (most recent call last)"), qPrintable(details));
        auto* jobs = w.findChild<widgets::JobsPanel*>();
        QVERIFY(jobs && jobs->model()->count(widgets::JobsModel::State::Failed) >= 1);
        bool shown = false;
        for (int r = 0; r < jobs->model()->rowCount(); ++r)
            shown = shown || jobs->model()
                                 ->data(jobs->model()->index(r, 0), Qt::ToolTipRole)
                                 .toString()
                                 .contains("Traceback (most recent call last)");
        QVERIFY(shown);
        QVERIFY2(w.statusBar()->currentMessage().startsWith("Failed after ") &&
                     w.statusBar()->currentMessage().contains("walk_envs.Walk.step raised"),
                 qPrintable(w.statusBar()->currentMessage()));
    }

    void cancelStopsAllWork()
    {
        gui::MainWindow w;
        QVERIFY(w.openExperiment(kExperiment, false));
        QVERIFY(w.waitUntilIdle(ltlens::testing::scaledMs(60000)));
        QSignalSpy evaluations(w.controller(), &gui::SearchController::evaluationFinished);
        QSignalSpy finished(w.controller(), &gui::SearchController::runFinished);
        w.controller()->startExhaustive();
        QVERIFY(waitFor([&] { return evaluations.count() >= 20; }, 60000));
        w.cancelRun();
        QVERIFY(waitFor([&] { return finished.count() == 1; }, 60000));
        QVERIFY(finished.front().at(0).toBool()); // reported as cancelled
        QVERIFY(!w.controller()->isBusy());
        QVERIFY(evaluations.count() < 1408);
    }
};

QTEST_MAIN(TestMainWindow)
#include "tst_main_window.moc"
