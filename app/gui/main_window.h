#pragma once

#include "logic/explanation.h"
#include "search/evaluation.h"
#include "store/run_result.h"

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include <QElapsedTimer>
#include <QMainWindow>

class QAction;
class QComboBox;
class QDockWidget;
class QLabel;
class QLineEdit;
class QMenu;
class QProgressBar;
class QSettings;
class QSortFilterProxyModel;
class QTableView;
class QTimer;

namespace ltlens::widgets {
class InspectorWidget;
class JobsPanel;
class LatticeView;
class ResultsTableModel;
class SearchTreeView;
} // namespace ltlens::widgets

namespace ltlens::gui {

class ExperimentPanel;
class RunDocument;
class RunSummaryView;
class StoreFollower;
class StatesPanel;
class TrainTargetDialog;
class SearchController;

// The explorer's window: docks for the experiment, lattice, search tree, inspector, states and
// distributions, results and jobs. All work runs in the SearchController; this class only
// routes its queued signals to the views and the user's actions to it.
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Loads asynchronously; returns false at once only when the file cannot be read. Use
    // waitUntilIdle() (tests, --screenshot) to block until it is done.
    bool openExperiment(const QString& path, bool interactive = true);
    bool openPolicy(const QString& path, bool interactive = true);
    bool openResults(const QString& path, bool interactive = true);
    // Opens (or, with create, makes) a run store: later runs re-use and write to it. Interactive
    // opens show its runs to pick one; otherwise `run` (> 0) is shown, or none.
    bool openStore(const QString& path, bool interactive = true, std::int64_t run = 0,
                   bool create = false);
    // Shows a run of the open store.
    bool showStoredRun(std::int64_t run, bool interactive = true);
    StoreFollower* follower() const { return m_follower; }
    // Opens runs of the open store side by side (RunCompareDialog). Runs of different
    // experiments are refused unless `force`, or, interactively, the user agrees.
    bool compareStoredRuns(const std::vector<std::int64_t>& runs, bool interactive = true,
                           bool force = false);
    void startSearch();
    void startExhaustive();
    void startLandscape();
    void startScreen();
    // Run > Train target: a dialog that trains a target policy for the selected candidate (or the
    // experiment's target formula) and can open it as the target. Returns the dialog (nullptr
    // when no experiment is open).
    TrainTargetDialog* openTrainTarget();
    void cancelRun();
    void selectCandidate(const logic::Explanation& e);
    void selectKey(const logic::CanonicalKey& key);
    // Processes events until loading and running are finished or the timeout passes.
    bool waitUntilIdle(int timeoutMs);
    QString lastError() const { return m_lastError; }
    // The states table shows the selected candidate's breakdown (not still computing it).
    bool showsSelectedStates() const;
    SearchController* controller() const { return m_controller; }
    void resetLayout();
    void setDarkPalette(bool dark);
    bool darkPalette() const { return m_dark; }
    bool exportTable(const QString& file); // by extension: .csv .md .tex .json
    // The states table of the selected candidate as CSV (store::statesCsv).
    bool exportStates(const QString& file);
    // Writes the open experiment, with the panel's `overrides` applied, as a new file.
    bool saveExperimentAs(const QString& file, const std::vector<std::string>& overrides = {});

protected:
    void closeEvent(QCloseEvent* event) override;
    void showEvent(QShowEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;

private:
    void confirmPolicyCode(const QString& file, const QString& problem, const QString& message);
    void createDocks();
    // Puts a finished (or partial) run into every view without recomputing anything.
    void showRun(const store::RunResult& run, const QString& source);
    void connectFollower();
    void createActions();
    void connectController();
    // The views' subscriptions to the document.
    void connectDocument();
    QDockWidget* addDock(const QString& title, const QString& name, QWidget* widget,
                         Qt::DockWidgetArea area);
    void onExperimentLoaded();
    // Bars for discrete actions (capture-the-flag), an empty density plot for continuous ones.
    void onEvaluation(int start, const search::CandidateEvaluation& e, bool cached);
    // Results table, lattice and inspector; no run's progress.
    void showEvaluation(const search::CandidateEvaluation& e);
    void refreshPlausible();
    void onStep(int start, const search::StepRecord& step,
                const std::vector<search::CandidateEvaluation>& c);
    void onRunFinished(bool cancelled, double seconds);
    void onBreakdown(const logic::CanonicalKey& key,
                     std::shared_ptr<const search::StateBreakdown> b);
    // Empties the states table and its views; `caption` says why.
    void updateStatus();
    void updateSummary();
    void showError(const QString& title, const QString& message, bool interactive,
                   const QString& details = {});
    void addRecent(const QString& path);
    void rebuildRecentMenu();
    void openAny(const QString& path);
    void setRunning(bool running);
    void saveViewOptions(QSettings& settings) const;
    void restoreViewOptions(const QSettings& settings);
    // Queues a view update for the next batch (see connectController).
    void defer(std::function<void()> update);
    void flushDeferred();

    SearchController* m_controller;
    // What the views show; they subscribe to its signals.
    RunDocument* m_document;
    ExperimentPanel* m_experimentPanel = nullptr;
    widgets::LatticeView* m_lattice = nullptr;
    widgets::SearchTreeView* m_tree = nullptr;
    widgets::InspectorWidget* m_inspector = nullptr;
    widgets::ResultsTableModel* m_results = nullptr;
    QSortFilterProxyModel* m_resultsProxy = nullptr;
    QTableView* m_resultsTable = nullptr;
    QLineEdit* m_resultsFilter = nullptr;
    QComboBox* m_verdictFilter = nullptr;
    RunSummaryView* m_summary = nullptr;
    StatesPanel* m_statesPanel = nullptr;
    widgets::JobsPanel* m_jobs = nullptr;
    QProgressBar* m_progress = nullptr;
    QLabel* m_statusLabel = nullptr;
    QLabel* m_storeLabel = nullptr;
    QMenu* m_recentMenu = nullptr;
    QAction* m_searchAction = nullptr;
    QAction* m_exhaustiveAction = nullptr;
    QAction* m_landscapeAction = nullptr;
    QAction* m_screenAction = nullptr;
    QAction* m_trainTargetAction = nullptr;
    QAction* m_pauseAction = nullptr;
    QAction* m_cancelAction = nullptr;
    QAction* m_darkAction = nullptr;
    QTimer* m_flushTimer = nullptr;
    // A stored run another process is still writing, kept in view (showStoredRun).
    StoreFollower* m_follower = nullptr;
    QString m_followedSource;
    std::vector<std::function<void()>> m_deferred;
    bool m_plausiblePending = false;
    QByteArray m_defaultState;
    std::function<void()> m_defaultSizes;
    bool m_restoredLayout = false;
    bool m_shown = false;
    QElapsedTimer m_runClock;
    int m_runTotal = 0;
    int m_runDone = 0;
    int m_startsFinished = 0;
    std::map<QString, double> m_runTraining; // running trainings: spec -> fraction of steps
    bool m_loading = false;
    // Whether the latest open came from a user (errors and questions in dialogs) or a script
    // (--screenshot, tests: errors in lastError() and the status bar, questions refused). The
    // open* calls set it; the asynchronous answers to them (load failures, a policy's code to
    // confirm, a run's failure) read it.
    bool m_askUser = false;
    bool m_dark = false;
    QString m_lastError;
    QString m_runError; // the running run's failure, kept for the status bar when it ends
    QString m_pendingPolicy;
};

} // namespace ltlens::gui
