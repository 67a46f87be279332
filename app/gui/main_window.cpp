#include "main_window.h"

#include "colormap.h"
#include "distribution_view.h"
#include "env/registry.h"
#include "event_wait.h"
#include "experiment_panel.h"
#include "inspector_widget.h"
#include "jobs_model.h"
#include "jobs_panel.h"
#include "lattice_view.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "policy/policy_file.h"
#include "results_table_model.h"
#include "run_compare_dialog.h"
#include "run_document.h"
#include "run_summary.h"
#include "runs_dialog.h"
#include "scene_view.h"
#include "screen_dialog.h"
#include "search/optimality_gap.h"
#include "search_controller.h"
#include "search_tree_view.h"
#include "states_panel.h"
#include "store/results_reader.h"
#include "store/run_compare.h"
#include "store/states_csv.h"
#include "store_follower.h"
#include "train_target_dialog.h"
#include "util/atomic_file.h"
#include "util/errors.h"
#include "util/input_file.h"

#include <fstream>
#include <limits>

#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSortFilterProxyModel>
#include <QSplitter>
#include <QStatusBar>
#include <QStyleFactory>
#include <QTableView>
#include <QTextBrowser>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>
#include <qcustomplot.h>

#include <ltlens/environment.h>

namespace ltlens::gui {

namespace {

// search.strategy of a run's stored experiment, empty when it has none.
std::string strategySetting(const nlohmann::json& experiment)
{
    const auto search = experiment.find("search");
    if (search == experiment.end() || !search->is_object())
        return {};
    return search->value("strategy", std::string());
}

// The one-line refusal of a path that is not a regular file (a folder, a FIFO, a device), empty
// for a regular file. Only stat: the loaders check the size when they read.
QString notARegularFile(const QString& path)
{
    try {
        checkInputFile(path.toStdString(), "input", std::numeric_limits<std::uintmax_t>::max());
    } catch (const InputError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}

// Filters the results table by text and by the filter verdict.
class ResultsFilter : public QSortFilterProxyModel {
public:
    using QSortFilterProxyModel::QSortFilterProxyModel;
    int verdict = 0; // 0 all, 1 passed, 2 filtered out
    void setVerdict(int v)
    {
        verdict = v;
        invalidateFilter();
    }

protected:
    bool filterAcceptsRow(int row, const QModelIndex& parent) const override
    {
        const auto* model = static_cast<const widgets::ResultsTableModel*>(sourceModel());
        const auto* e = model->at(row);
        if (!e)
            return false;
        if (verdict == 1 && !e->passedFilter)
            return false;
        if (verdict == 2 && e->passedFilter)
            return false;
        return QSortFilterProxyModel::filterAcceptsRow(row, parent);
    }
};

QPalette darkPaletteValues()
{
    QPalette p;
    p.setColor(QPalette::Window, QColor(37, 37, 38));
    p.setColor(QPalette::WindowText, QColor(230, 230, 230));
    p.setColor(QPalette::Base, QColor(30, 30, 30));
    p.setColor(QPalette::AlternateBase, QColor(45, 45, 48));
    p.setColor(QPalette::Text, QColor(230, 230, 230));
    p.setColor(QPalette::Button, QColor(50, 50, 52));
    p.setColor(QPalette::ButtonText, QColor(230, 230, 230));
    p.setColor(QPalette::Highlight, QColor(38, 110, 190));
    p.setColor(QPalette::HighlightedText, Qt::white);
    p.setColor(QPalette::ToolTipBase, QColor(50, 50, 52));
    p.setColor(QPalette::ToolTipText, QColor(230, 230, 230));
    p.setColor(QPalette::PlaceholderText, QColor(150, 150, 150));
    p.setColor(QPalette::Mid, QColor(90, 90, 90));
    // setColor above sets every group; disabled widgets must look disabled.
    const QColor disabled(120, 120, 120);
    for (auto role : {QPalette::WindowText, QPalette::Text, QPalette::ButtonText})
        p.setColor(QPalette::Disabled, role, disabled);
    p.setColor(QPalette::Disabled, QPalette::Highlight, QColor(70, 70, 72));
    return p;
}

} // namespace

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent)
    , m_controller(new SearchController(this))
    , m_document(new RunDocument(this))
{
    setWindowTitle(tr("ltlens"));
    setAcceptDrops(true);
    setDockNestingEnabled(true);
    m_flushTimer = new QTimer(this);
    m_flushTimer->setSingleShot(true);
    m_flushTimer->setInterval(100);
    connect(m_flushTimer, &QTimer::timeout, this, &MainWindow::flushDeferred);
    m_follower = new StoreFollower(this);
    connectFollower();
    createDocks();
    createActions();
    connectDocument();
    connectController();
    m_progress = new QProgressBar(this);
    m_progress->setMaximumWidth(240);
    m_progress->setTextVisible(true);
    m_progress->setVisible(false);
    m_statusLabel = new QLabel(this);
    m_storeLabel = new QLabel(this);
    statusBar()->addPermanentWidget(m_storeLabel);
    statusBar()->addPermanentWidget(m_statusLabel);
    statusBar()->addPermanentWidget(m_progress);
    statusBar()->showMessage(tr("Open an experiment (Ctrl+O) or drop a file here."));
    resize(1500, 950);
    m_defaultState = saveState(); // the arrangement; m_defaultSizes sets the sizes
    QSettings settings;
    m_restoredLayout = settings.contains("window/state");
    if (m_restoredLayout) {
        restoreGeometry(settings.value("window/geometry").toByteArray());
        restoreState(settings.value("window/state").toByteArray());
    }
    setDarkPalette(settings.value("view/dark", false).toBool());
    restoreViewOptions(settings);
    rebuildRecentMenu();
    auto* timer = new QTimer(this);
    connect(timer, &QTimer::timeout, this, &MainWindow::updateStatus);
    timer->start(250);
}

MainWindow::~MainWindow() = default;

QDockWidget* MainWindow::addDock(const QString& title, const QString& name, QWidget* widget,
                                 Qt::DockWidgetArea area)
{
    auto* dock = new QDockWidget(title, this);
    dock->setObjectName(name);
    dock->setWidget(widget);
    addDockWidget(area, dock);
    return dock;
}

void MainWindow::createDocks()
{
    m_lattice = new widgets::LatticeView(this);
    auto* latticeBox = new QWidget(this);
    auto* lb = new QVBoxLayout(latticeBox);
    lb->setContentsMargins(2, 2, 2, 2);
    auto* find = new QLineEdit(latticeBox);
    find->setPlaceholderText(tr("Find a formula in the lattice..."));
    find->setClearButtonEnabled(true);
    lb->addWidget(find);
    lb->addWidget(m_lattice, 1);
    connect(find, &QLineEdit::returnPressed, this, [this, find] {
        if (!m_lattice->find(find->text()))
            statusBar()->showMessage(tr("No candidate matches '%1'").arg(find->text()), 4000);
    });
    setCentralWidget(latticeBox);

    m_tree = new widgets::SearchTreeView(this);
    auto* treeDock = addDock(tr("Search tree"), "dock.tree", m_tree, Qt::RightDockWidgetArea);

    // Scrollable, so that its content never forces the window taller than the screen.
    auto* inspectorScroll = new QScrollArea(this);
    inspectorScroll->setWidgetResizable(true);
    inspectorScroll->setFrameShape(QFrame::NoFrame);
    m_inspector = new widgets::InspectorWidget(inspectorScroll);
    inspectorScroll->setWidget(m_inspector);
    auto* inspectorDock = addDock(tr("Candidate inspector"), "dock.inspector", inspectorScroll,
                                  Qt::RightDockWidgetArea);

    m_experimentPanel = new ExperimentPanel(this);
    auto* experimentDock =
        addDock(tr("Experiment"), "dock.experiment", m_experimentPanel, Qt::LeftDockWidgetArea);

    // States and distributions.
    m_statesPanel = new StatesPanel(m_controller, this);
    connect(m_statesPanel, &StatesPanel::message, this,
            [this](const QString& text) { statusBar()->showMessage(text); });
    auto* statesDock = addDock(tr("States and distributions"), "dock.states", m_statesPanel,
                               Qt::BottomDockWidgetArea);

    // Results.
    auto* resultsBox = new QWidget(this);
    auto* rb = new QVBoxLayout(resultsBox);
    rb->setContentsMargins(2, 2, 2, 2);
    auto* filters = new QHBoxLayout;
    m_resultsFilter = new QLineEdit(resultsBox);
    m_resultsFilter->setObjectName("filter.results");
    m_resultsFilter->setPlaceholderText(tr("Filter by formula text..."));
    m_resultsFilter->setClearButtonEnabled(true);
    m_verdictFilter = new QComboBox(resultsBox);
    m_verdictFilter->setObjectName("filter.verdict");
    m_verdictFilter->addItems({tr("all candidates"), tr("passed the filter"), tr("filtered out")});
    filters->addWidget(m_resultsFilter, 1);
    filters->addWidget(m_verdictFilter);
    rb->addLayout(filters);
    m_results = new widgets::ResultsTableModel(this);
    auto* proxy = new ResultsFilter(this);
    m_resultsProxy = proxy;
    proxy->setSourceModel(m_results);
    proxy->setSortRole(widgets::ResultsTableModel::SortRole);
    proxy->setFilterKeyColumn(widgets::ResultsTableModel::Formula);
    proxy->setFilterRole(Qt::ToolTipRole);
    proxy->setFilterCaseSensitivity(Qt::CaseInsensitive);
    m_resultsTable = new QTableView(resultsBox);
    m_resultsTable->setModel(proxy);
    m_resultsTable->setSortingEnabled(true);
    m_resultsTable->sortByColumn(widgets::ResultsTableModel::Rank, Qt::AscendingOrder);
    m_resultsTable->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_resultsTable->verticalHeader()->hide();
    m_resultsTable->setAlternatingRowColors(true);
    m_resultsTable->horizontalHeader()->setSectionResizeMode(widgets::ResultsTableModel::Formula,
                                                             QHeaderView::Stretch);
    m_resultsTable->horizontalHeader()->setSectionResizeMode(widgets::ResultsTableModel::Replicates,
                                                             QHeaderView::ResizeToContents);
    rb->addWidget(m_resultsTable, 3);
    m_summary = new RunSummaryView(resultsBox);
    rb->addWidget(m_summary, 2);
    auto* resultsDock =
        addDock(tr("Results"), "dock.results", resultsBox, Qt::BottomDockWidgetArea);
    connect(m_resultsFilter, &QLineEdit::textChanged, proxy,
            &QSortFilterProxyModel::setFilterFixedString);
    connect(m_verdictFilter, qOverload<int>(&QComboBox::currentIndexChanged), this,
            [proxy](int v) { proxy->setVerdict(v); });
    connect(m_resultsTable->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
            [this](const QModelIndex& current) {
                if (!current.isValid())
                    return;
                if (const auto* e = m_results->at(m_resultsProxy->mapToSource(current).row()))
                    if (m_document->selectedKey() != e->key)
                        selectCandidate(e->canonical);
            });

    // Jobs.
    m_jobs = new widgets::JobsPanel(this);
    auto* jobsDock = addDock(tr("Jobs"), "dock.jobs", m_jobs, Qt::BottomDockWidgetArea);
    connect(m_jobs, &widgets::JobsPanel::cancelAllRequested, this, &MainWindow::cancelRun);
    connect(m_jobs, &widgets::JobsPanel::cancelJobRequested, m_controller,
            &SearchController::cancelJob);

    // Lattice in the middle, the growing search tree above the inspector on the right, the
    // tables tabbed along the bottom.
    tabifyDockWidget(resultsDock, statesDock);
    tabifyDockWidget(statesDock, jobsDock);
    resultsDock->raise();
    splitDockWidget(treeDock, inspectorDock, Qt::Vertical);
    m_defaultSizes = [this, experimentDock, treeDock, inspectorDock, resultsDock] {
        resizeDocks({resultsDock}, {250}, Qt::Vertical);
        resizeDocks({experimentDock, treeDock}, {290, 600}, Qt::Horizontal);
        resizeDocks({treeDock, inspectorDock}, {330, 240}, Qt::Vertical);
    };

    connect(m_lattice, &widgets::LatticeView::nodeSelected, this, &MainWindow::selectKey);
    connect(m_tree, &widgets::SearchTreeView::nodeSelected, this, &MainWindow::selectKey);
    connect(m_inspector, &widgets::InspectorWidget::candidateActivated, this,
            &MainWindow::selectCandidate);
    connect(m_inspector, &widgets::InspectorWidget::evaluateRequested, this,
            [this](const logic::Explanation& e) {
                if (!m_controller->isReady()) {
                    statusBar()->showMessage(
                        tr("Load an experiment with a target to evaluate candidates."), 4000);
                    return;
                }
                const int id = m_controller->evaluateSpec(e);
                if (id >= 0)
                    m_jobs->model()->addQueued(
                        id, QString::fromStdString(logic::canonicalString(
                                e, m_controller->experiment().predicates.names())));
            });
    connect(m_experimentPanel, &ExperimentPanel::applyRequested, this,
            [this](const std::vector<std::string>& o) {
                if (m_controller->experimentPath().isEmpty())
                    return;
                m_loading = true;
                m_controller->loadExperiment(m_controller->experimentPath(), m_pendingPolicy, o);
            });
    connect(m_experimentPanel, &ExperimentPanel::saveRequested, this,
            [this](const std::vector<std::string>& o) {
                if (m_controller->experimentPath().isEmpty())
                    return;
                const QString file = QFileDialog::getSaveFileName(this, tr("Save experiment"), {},
                                                                  tr("Experiments (*.json)"));
                if (!file.isEmpty())
                    saveExperimentAs(file, o);
            });
}

void MainWindow::createActions()
{
    auto* file = menuBar()->addMenu(tr("&File"));
    auto* openExp = file->addAction(tr("&Open experiment..."), this, [this] {
        const QString p = QFileDialog::getOpenFileName(this, tr("Open experiment"), {},
                                                       tr("Experiments (*.json)"));
        if (!p.isEmpty())
            openExperiment(p);
    });
    openExp->setShortcut(QKeySequence::Open);
    auto* openPol = file->addAction(tr("Open &policy..."), this, [this] {
        const QString p = QFileDialog::getOpenFileName(this, tr("Open policy"), {},
                                                       tr("Policies (*.ltp *.pt);;All files (*)"));
        if (!p.isEmpty())
            openPolicy(p);
    });
    openPol->setShortcut(tr("Ctrl+Shift+P"));
    auto* openRes = file->addAction(tr("Open &results..."), this, [this] {
        const QString p = QFileDialog::getOpenFileName(this, tr("Open results"), {},
                                                       tr("Results (results.json *.json)"));
        if (!p.isEmpty())
            openResults(p);
    });
    openRes->setShortcut(tr("Ctrl+Shift+O"));
    auto* openStoreAction = file->addAction(tr("Open run &store..."), this, [this] {
        const QString p =
            QFileDialog::getOpenFileName(this, tr("Open run store"), {}, tr("Run stores (*.db)"));
        if (!p.isEmpty())
            openStore(p);
    });
    openStoreAction->setShortcut(tr("Ctrl+Shift+S"));
    file->addAction(tr("&Compare runs..."), this, [this] {
        const auto st = m_controller->runStore();
        if (!st) {
            showError(tr("No run store"), tr("Open a run store first."), true);
            return;
        }
        RunsDialog dialog(QString::fromStdString(st->file().filename().string()), st->runs(), this);
        if (dialog.exec() == QDialog::Accepted && dialog.selectedRuns().size() >= 2)
            compareStoredRuns(dialog.selectedRuns());
    });
    file->addAction(tr("&New run store..."), this, [this] {
        const QString p = QFileDialog::getSaveFileName(this, tr("New run store"), "runs.db",
                                                       tr("Run stores (*.db)"));
        if (!p.isEmpty())
            openStore(p, false, 0, true);
    });
    m_recentMenu = file->addMenu(tr("Recent files"));
    file->addSeparator();
    auto* exportMenu = file->addMenu(tr("&Export"));
    exportMenu->addAction(tr("Results table..."), this, [this] {
        const QString f = QFileDialog::getSaveFileName(
            this, tr("Export results"), "results.csv",
            tr("CSV (*.csv);;Markdown (*.md);;LaTeX (*.tex);;JSON (*.json)"));
        if (!f.isEmpty() && !exportTable(f))
            showError(tr("Export failed"), m_lastError, true);
    });
    exportMenu->addAction(tr("States table..."), this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Export states"), "states.csv",
                                                       tr("CSV (*.csv)"));
        if (!f.isEmpty() && !exportStates(f))
            showError(tr("Export failed"), m_lastError, true);
    });
    exportMenu->addAction(tr("Lattice image..."), this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Export lattice"), "lattice.svg",
                                                       tr("SVG (*.svg);;PNG (*.png)"));
        if (!f.isEmpty())
            m_lattice->exportImage(f);
    });
    exportMenu->addAction(tr("Search tree image..."), this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Export search tree"), "tree.svg",
                                                       tr("SVG (*.svg);;PNG (*.png)"));
        if (!f.isEmpty())
            m_tree->exportImage(f);
    });
    exportMenu->addAction(tr("Distribution plot..."), this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Export plot"), "distribution.pdf",
                                                       tr("PDF (*.pdf);;PNG (*.png)"));
        if (f.endsWith(".pdf"))
            m_statesPanel->distribution()->plot()->savePdf(f);
        else if (!f.isEmpty())
            m_statesPanel->distribution()->plot()->savePng(f, 0, 0, 2.0);
    });
    exportMenu->addAction(tr("Weight and KL plots..."), this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Export plots"), "weights.pdf",
                                                       tr("PDF (*.pdf);;PNG (*.png)"));
        if (f.isEmpty())
            return;
        const QString base = f.left(f.lastIndexOf('.'));
        const QString ext = f.mid(f.lastIndexOf('.'));
        const auto* plots = m_statesPanel->plots();
        for (auto [plot, suffix] :
             {std::pair{plots->weightsPlot(), "_weights"}, {plots->contributionsPlot(), "_kl"}}) {
            if (ext == ".pdf")
                plot->savePdf(base + suffix + ext);
            else
                plot->savePng(base + suffix + ext, 0, 0, 2.0);
        }
    });
    exportMenu->addAction(tr("Convergence curve..."), this, [this] {
        const QString f = QFileDialog::getSaveFileName(this, tr("Export plot"), "convergence.pdf",
                                                       tr("PDF (*.pdf);;PNG (*.png)"));
        if (f.endsWith(".pdf"))
            m_jobs->curvePlot()->savePdf(f);
        else if (!f.isEmpty())
            m_jobs->curvePlot()->savePng(f, 0, 0, 2.0);
    });
    auto* copy = file->addAction(tr("&Copy selected rows"), this, [this] {
        QStringList lines;
        for (const auto& idx : m_resultsTable->selectionModel()->selectedRows()) {
            if (const auto* e = m_results->at(m_resultsProxy->mapToSource(idx).row()))
                lines << QString("%1\t%2\t%3")
                             .arg(QString::fromStdString(e->spec))
                             .arg(e->rankedScore(), 0, 'e', 6)
                             .arg(e->expectedReturn);
        }
        QApplication::clipboard()->setText(lines.join('\n'));
    });
    copy->setShortcut(QKeySequence::Copy);
    file->addSeparator();
    auto* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);

    auto* run = menuBar()->addMenu(tr("&Run"));
    m_searchAction = run->addAction(tr("&Start search"), this, &MainWindow::startSearch);
    m_searchAction->setShortcut(tr("Ctrl+R"));
    m_exhaustiveAction =
        run->addAction(tr("&Exhaustive evaluation"), this, &MainWindow::startExhaustive);
    m_exhaustiveAction->setShortcut(tr("Ctrl+E"));
    m_landscapeAction = run->addAction(tr("&Landscape"), this, &MainWindow::startLandscape);
    m_landscapeAction->setToolTip(
        tr("Evaluate every candidate, then replay the greedy search from every start: how often "
           "one start finds the optimum, and where the others end"));
    m_screenAction = run->addAction(tr("Sc&reen by fidelity"), this, &MainWindow::startScreen);
    m_screenAction->setToolTip(tr("Every candidate ranked by how much more often the target's "
                                  "episodes satisfy it than a random policy's; trains nothing"));
    m_trainTargetAction = run->addAction(tr("&Train target…"), this, [this] { openTrainTarget(); });
    m_trainTargetAction->setToolTip(
        tr("Train a target policy for a formula, watch its learning curve, and open it"));
    m_pauseAction = run->addAction(tr("&Pause"));
    m_pauseAction->setCheckable(true);
    m_pauseAction->setShortcut(tr("Ctrl+P"));
    connect(m_pauseAction, &QAction::toggled, this,
            [this](bool on) { m_controller->setPaused(on); });
    m_cancelAction = run->addAction(tr("&Cancel"), this, &MainWindow::cancelRun);
    m_cancelAction->setShortcut(Qt::Key_Escape);

    auto* view = menuBar()->addMenu(tr("&View"));
    for (auto* dock : findChildren<QDockWidget*>())
        view->addAction(dock->toggleViewAction());
    view->addSeparator();
    view->addAction(tr("Reset layout"), this, &MainWindow::resetLayout);
    m_darkAction = view->addAction(tr("Dark palette"));
    m_darkAction->setCheckable(true);
    connect(m_darkAction, &QAction::toggled, this, &MainWindow::setDarkPalette);
    view->addAction(tr("Reset lattice view"), this, [this] { m_lattice->resetView(); });

    auto* bar = addToolBar(tr("Main"));
    bar->setObjectName("toolbar.main");
    bar->addAction(openExp);
    bar->addAction(openPol);
    bar->addSeparator();
    bar->addAction(m_searchAction);
    bar->addAction(m_exhaustiveAction);
    bar->addAction(m_pauseAction);
    bar->addAction(m_cancelAction);
    setRunning(false);
}

void MainWindow::connectDocument()
{
    connect(m_document, &RunDocument::wasReset, this, [this](const RunDocument::Frame& f) {
        m_lattice->setSpace(f.space);
        m_lattice->clearEvaluations();
        m_lattice->clearSearchPaths();
        m_lattice->setTarget(f.target);
        m_tree->clear();
        m_tree->setNames(f.names);
        m_results->clear();
        m_results->setNames(f.names);
        m_results->setTarget(f.target);
        m_results->setNearTieTolerance(f.nearTieTolerance);
        m_results->setRankByReplicateMean(f.rankByReplicateMean);
    });
    connect(m_document, &RunDocument::evaluationAdded, this,
            [this](const search::CandidateEvaluation& e) {
                m_results->upsert(e);
                m_lattice->setEvaluation(e);
            });
    connect(m_document, &RunDocument::stepAdded, m_tree, &widgets::SearchTreeView::addStep);
    connect(m_document, &RunDocument::searchesCleared, this, [this] {
        m_tree->clear();
        m_tree->setNames(m_document->frame().names);
        m_lattice->clearSearchPaths();
    });
    connect(m_document, &RunDocument::selectionChanged, this, [this](const logic::Explanation& e) {
        const auto key = logic::canonicalKey(e);
        m_inspector->showCandidate(e, m_results->rankOf(key));
        m_lattice->select(key);
        m_tree->select(key);
        if (auto row = m_results->rowOf(key)) {
            const QModelIndex idx = m_resultsProxy->mapFromSource(m_results->index(*row, 0));
            if (idx.isValid()) {
                QSignalBlocker block(m_resultsTable->selectionModel());
                m_resultsTable->selectRow(idx.row());
                m_resultsTable->scrollTo(idx);
            }
        }
    });
}

void MainWindow::connectController()
{
    connect(m_controller, &SearchController::experimentLoaded, this,
            &MainWindow::onExperimentLoaded);
    connect(m_controller, &SearchController::loadFailed, this, [this](const QString& message) {
        m_loading = false;
        m_experimentPanel->showError(message);
        showError(tr("Cannot open"), message, m_askUser);
    });
    connect(m_controller, &SearchController::untrustedPolicy, this,
            [this](const QString& file, const QString& problem, const QString& message) {
                confirmPolicyCode(file, problem, message);
            });
    connect(m_controller, &SearchController::runStarted, this,
            [this](const QString& kind, int total) {
                m_runClock.start();
                m_runTotal = total;
                m_runDone = 0;
                m_runTraining.clear();
                m_startsFinished = 0;
                m_runError.clear();
                m_jobs->model()->clear();
                statusBar()->showMessage(tr("Running %1...").arg(kind));
                setRunning(true);
            });
    // A run reports dozens of evaluations a second; the views take them in batches at most ten
    // times a second, so the GUI thread repaints once per batch instead of once per event.
    connect(m_controller, &SearchController::evaluationStarted, this,
            [this](int start, const QString& spec) {
                defer([this, start, spec] { m_jobs->model()->searchStarted(start, spec); });
            });
    connect(m_controller, &SearchController::trainingProgressed, this,
            [this](int start, const QString& spec, const learn::TrainProgress& p) {
                defer([this, start, spec, p] {
                    m_jobs->model()->trainingProgress(start, spec, p);
                    m_runTraining[spec] = p.totalSteps > 0 ? static_cast<double>(p.steps) /
                                                                 static_cast<double>(p.totalSteps)
                                                           : 0.0;
                });
            });
    connect(m_controller, &SearchController::jobTrainingProgressed, m_jobs->model(),
            &widgets::JobsModel::jobTrainingProgress);
    connect(m_controller, &SearchController::jobRunning, m_jobs->model(),
            &widgets::JobsModel::markRunning);
    connect(m_controller, &SearchController::jobFinished, this,
            [this](int id, const search::CandidateEvaluation& e, bool cached) {
                m_jobs->model()->finished(id, -1, e, cached);
            });
    connect(m_controller, &SearchController::jobFailed, this,
            [this](int id, const QString& message, bool cancelled) {
                if (cancelled)
                    m_jobs->model()->cancelled(id);
                else
                    m_jobs->model()->failed(id, message);
            });
    connect(m_controller, &SearchController::evaluationFinished, this,
            [this](int start, const search::CandidateEvaluation& e, bool cached) {
                defer([this, start, e, cached] { onEvaluation(start, e, cached); });
            });
    connect(m_controller, &SearchController::evaluatedOnDemand, this,
            [this](const search::CandidateEvaluation& e, bool) {
                defer([this, e] { showEvaluation(e); });
            });
    connect(m_controller, &SearchController::stepFinished, this,
            [this](int start, const search::StepRecord& step,
                   const std::vector<search::CandidateEvaluation>& c) {
                defer([this, start, step, c] { onStep(start, step, c); });
            });
    connect(m_controller, &SearchController::searchFinished, this,
            [this](const search::SearchTrace& t) {
                flushDeferred();
                ++m_startsFinished;
                std::vector<logic::CanonicalKey> path;
                for (const auto& p : t.path)
                    path.push_back(logic::canonicalKey(p));
                m_lattice->setSearchPath(t.start, path);
                if (t.best)
                    m_tree->setBest(t.start, *t.best);
                updateSummary();
            });
    connect(m_controller, &SearchController::runFinished, this, &MainWindow::onRunFinished);
    connect(m_controller, &SearchController::screenReady, this,
            [this](const std::vector<search::ScreenRow>& rows,
                   const std::vector<logic::Explanation>& formulas, const QString& how) {
                auto* dialog = new ScreenDialog(rows, formulas, how, this);
                dialog->setAttribute(Qt::WA_DeleteOnClose);
                connect(dialog, &ScreenDialog::candidateChosen, this, &MainWindow::selectCandidate);
                dialog->show();
            });
    connect(m_controller, &SearchController::breakdownReady, this, &MainWindow::onBreakdown);
    connect(m_controller, &SearchController::failed, this,
            [this](const QString& message, const QString& details) {
                if (!details.isEmpty())
                    m_jobs->model()->failUnfinished(message + "\n\n" + details);
                m_runError = message;
                showError(tr("Error"), message, m_askUser, details);
            });
}

bool MainWindow::saveExperimentAs(const QString& file, const std::vector<std::string>& overrides)
{
    try {
        Experiment ex = loadExperiment(m_controller->experimentPath().toStdString(), overrides);
        // Paths stay valid from the new file's folder.
        ex.file = std::filesystem::path(file.toStdString());
        // Every field, defaults included: a setting edited in the panel is kept even where the
        // compact form leaves it out (the PPO settings of a soft-VI experiment, for one).
        writeFileAtomically(file.toStdString(), toCompleteJson(ex).dump(2) + "\n");
        statusBar()->showMessage(tr("Saved %1").arg(file), 4000);
        m_lastError.clear();
        return true;
    } catch (const std::exception& e) {
        m_lastError = QString::fromStdString(e.what());
        m_experimentPanel->showError(m_lastError);
        return false;
    }
}

bool MainWindow::openExperiment(const QString& path, bool interactive)
{
    m_askUser = interactive;
    if (!QFileInfo(path).isReadable()) {
        showError(tr("Cannot open experiment"), tr("%1: cannot open the file").arg(path),
                  interactive);
        return false;
    }
    // Before anything reads it: a FIFO would block the window in open(), a device never ends.
    if (const QString kind = notARegularFile(path); !kind.isEmpty()) {
        showError(tr("Cannot open experiment"), kind, interactive);
        return false;
    }
    if (path.endsWith(".json") && store::isResultsFile(path.toStdString()))
        return openResults(path, interactive);
    if (m_controller->isBusy()) {
        showError(tr("Busy"), tr("A run is in progress; cancel it first."), interactive);
        return false;
    }
    m_loading = true;
    m_pendingPolicy.clear();
    statusBar()->showMessage(tr("Loading %1...").arg(path));
    m_controller->loadExperiment(path);
    addRecent(path);
    return true;
}

// A policy whose TorchScript code is outside the allow-list runs only once the user, who opened
// it, says so; without a user to ask (screenshots, scripted runs) it is refused like bad input.
void MainWindow::confirmPolicyCode(const QString& file, const QString& problem,
                                   const QString& message)
{
    const bool interactive = m_askUser;
    if (interactive) {
        QMessageBox box(QMessageBox::Warning, tr("Run the policy's code?"),
                        tr("%1\n\n%2.\n\nA TorchScript file is a program. This one does more "
                           "than compute with tensors, so it could read or change your files. "
                           "Run it only if you trust the person who made it.")
                            .arg(QFileInfo(file).fileName(), problem),
                        QMessageBox::Yes | QMessageBox::Cancel, this);
        box.button(QMessageBox::Yes)->setText(tr("Run its code"));
        box.setDefaultButton(QMessageBox::Cancel);
        if (box.exec() == QMessageBox::Yes) {
            try {
                policy::trustPolicyCodeOf(file.toStdString());
                m_controller->retryLastLoad();
                return;
            } catch (const std::exception& e) {
                showError(tr("Cannot open policy"), QString::fromStdString(e.what()), interactive);
            }
        }
    }
    m_loading = false;
    m_experimentPanel->showError(message);
    showError(tr("Cannot open"), message, interactive);
}

bool MainWindow::openPolicy(const QString& path, bool interactive)
{
    m_askUser = interactive;
    if (m_controller->experimentPath().isEmpty()) {
        showError(tr("Open an experiment first"),
                  tr("A policy is explained within an experiment; open one first."), interactive);
        return false;
    }
    if (!QFileInfo(path).isReadable()) {
        showError(tr("Cannot open policy"), tr("%1: cannot open the file").arg(path), interactive);
        return false;
    }
    if (const QString kind = notARegularFile(path); !kind.isEmpty()) {
        showError(tr("Cannot open policy"), kind, interactive);
        return false;
    }
    m_loading = true;
    m_pendingPolicy = path;
    m_controller->loadExperiment(m_controller->experimentPath(), path);
    addRecent(path);
    return true;
}

bool MainWindow::openResults(const QString& path, bool interactive)
{
    m_askUser = interactive;
    try {
        const store::RunResult run = store::readResultsJson(path.toStdString());
        showRun(run, QFileInfo(path).absoluteFilePath() + tr(" (results)"));
        statusBar()->showMessage(tr("Opened results %1: %2 candidates, %3 searches")
                                     .arg(path)
                                     .arg(run.evaluations.size())
                                     .arg(run.searches.size()));
        addRecent(path);
        m_lastError.clear();
        return true;
    } catch (const std::exception& e) {
        showError(tr("Cannot open results"), QString::fromStdString(e.what()), interactive);
        return false;
    }
}

bool MainWindow::openStore(const QString& path, bool interactive, std::int64_t run, bool create)
{
    m_askUser = interactive;
    if (m_controller->isBusy()) {
        showError(tr("Busy"), tr("A run is in progress; cancel it first."), interactive);
        return false;
    }
    if (!create && !QFileInfo::exists(path)) {
        showError(tr("Cannot open run store"), tr("%1: no such run store").arg(path), interactive);
        return false;
    }
    m_follower->stop();
    std::shared_ptr<store::RunStore> opened;
    std::vector<store::RunSummary> runs;
    try {
        opened = std::make_shared<store::RunStore>(path.toStdString());
        runs = opened->runs();
    } catch (const std::exception& e) {
        // A store nobody may write can still be browsed; new runs are then not stored.
        const QString message = QString::fromStdString(e.what());
        opened.reset();
        if (!create && message.contains(": cannot write (")) {
            try {
                store::StoreOptions readOnly;
                readOnly.readOnly = true;
                opened = std::make_shared<store::RunStore>(path.toStdString(), readOnly);
                runs = opened->runs();
            } catch (const std::exception&) {
                opened.reset();
            }
        }
        if (!opened) {
            showError(tr("Cannot open run store"), message, interactive);
            return false;
        }
    }
    m_controller->setStore(opened);
    const QString readOnlyNote = opened->readOnly() ? tr(" (read-only)") : QString();
    m_storeLabel->setText(tr("Store: %1%2").arg(QFileInfo(path).fileName(), readOnlyNote));
    m_storeLabel->setToolTip(QFileInfo(path).absoluteFilePath());
    addRecent(path);
    m_lastError.clear();
    statusBar()->showMessage(
        opened->readOnly()
            ? tr("Run store %1 (read-only): %2 runs; new runs are not stored")
                  .arg(path)
                  .arg(runs.size())
            : tr("Run store %1: %2 runs; new runs are stored in it").arg(path).arg(runs.size()));
    if (interactive && !runs.empty()) {
        RunsDialog dialog(QFileInfo(path).fileName(), runs, this);
        if (dialog.exec() != QDialog::Accepted)
            return true;
        if (dialog.compareChosen())
            return compareStoredRuns(dialog.selectedRuns(), interactive);
        if (dialog.selectedRun() > 0)
            return showStoredRun(dialog.selectedRun(), interactive);
        return true;
    }
    return run > 0 ? showStoredRun(run, interactive) : true;
}

bool MainWindow::compareStoredRuns(const std::vector<std::int64_t>& ids, bool interactive,
                                   bool force)
{
    const auto st = m_controller->runStore();
    if (!st) {
        showError(tr("No run store"), tr("Open a run store first."), interactive);
        return false;
    }
    if (ids.size() < 2) {
        showError(tr("Cannot compare runs"), tr("Select two or more runs to compare."),
                  interactive);
        return false;
    }
    std::vector<store::RunResult> runs;
    QString note;
    try {
        for (const auto id : ids)
            runs.push_back(st->loadRun(id));
        for (size_t k = 1; k < runs.size() && note.isEmpty(); ++k)
            if (const auto diff = store::experimentDifference(runs[0], runs[k]); !diff.empty())
                note = tr("Runs %1 and %2 are not of one experiment: %3.")
                           .arg(ids[0])
                           .arg(ids[k])
                           .arg(QString::fromStdString(diff));
    } catch (const std::exception& e) {
        showError(tr("Cannot compare runs"), QString::fromStdString(e.what()), interactive);
        return false;
    }
    if (!note.isEmpty() && !force) {
        const bool anyway =
            interactive &&
            QMessageBox::question(this, tr("Compare runs"), note + tr(" Compare them anyway?")) ==
                QMessageBox::Yes;
        if (!anyway) {
            showError(tr("Cannot compare runs"), note, false);
            return false;
        }
    }
    const QString storeName = QString::fromStdString(st->file().filename().string());
    auto* dialog = new RunCompareDialog(storeName, ids, runs, note, this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    dialog->show();
    m_lastError.clear();
    statusBar()->showMessage(tr("%1 runs of %2 side by side").arg(ids.size()).arg(storeName));
    return true;
}

bool MainWindow::showStoredRun(std::int64_t id, bool interactive)
{
    m_askUser = interactive;
    const auto st = m_controller->runStore();
    if (!st) {
        showError(tr("No run store"), tr("Open a run store first."), interactive);
        return false;
    }
    try {
        const store::RunResult run = st->loadRun(id);
        m_followedSource =
            tr("%1, run %2").arg(QString::fromStdString(st->file().string())).arg(id);
        showRun(run, m_followedSource);
        statusBar()->showMessage(tr("Run %1 of %2: %3 candidates, %4 searches")
                                     .arg(id)
                                     .arg(QString::fromStdString(st->file().filename().string()))
                                     .arg(run.evaluations.size())
                                     .arg(run.searches.size()));
        // A run another process is still writing (a cluster job) grows in view.
        if (m_follower->follow(st, id))
            statusBar()->showMessage(
                tr("Run %1 of %2 is still running: the view follows it (every %3 s)")
                    .arg(id)
                    .arg(QString::fromStdString(st->file().filename().string()))
                    .arg(m_follower->intervalMs() / 1000));
        m_lastError.clear();
        return true;
    } catch (const std::exception& e) {
        showError(tr("Cannot show the run"), QString::fromStdString(e.what()), interactive);
        return false;
    }
}

void MainWindow::showRun(const store::RunResult& run, const QString& source)
{
    // Views of a finished run: lattice over its space, tree, results.
    logic::SpaceOptions options{static_cast<int>(run.predicateNames.size()), true, false};
    if (run.experiment.contains("search")) {
        options.clauses = run.experiment["search"].value("clauses", true);
        options.unusedPredicates = run.experiment["search"].value("unused_predicates", false);
    }
    RunDocument::Frame frame;
    frame.space = std::make_shared<const logic::ExplanationSpace>(options, run.predicateNames);
    frame.names = run.predicateNames;
    if (run.targetSpec)
        frame.target = logic::canonicalKey(*run.targetSpec);
    if (run.experiment.contains("evaluation"))
        frame.nearTieTolerance = run.experiment["evaluation"].value("near_tie_tolerance", 0.01);
    frame.rankByReplicateMean =
        !run.raceRounds.empty() || strategySetting(run.experiment) == "racing";
    m_document->reset(std::move(frame));
    // The jobs panel lists the run's evaluations as taken from the store, each with the learning
    // curve it was stored with.
    m_jobs->model()->clear();
    for (const auto& e : run.evaluations) {
        m_document->addEvaluation(e);
        m_jobs->model()->finished(-1, -1, e, true);
    }
    std::unordered_map<logic::CanonicalKey, const search::CandidateEvaluation*,
                       logic::CanonicalKeyHash>
        byKey;
    for (const auto& e : run.evaluations)
        byKey.emplace(e.key, &e);
    for (const auto& t : run.searches) {
        for (const auto& step : t.steps) {
            std::vector<search::CandidateEvaluation> cands;
            for (const auto& k : step.candidates)
                if (auto it = byKey.find(k); it != byKey.end())
                    cands.push_back(*it->second);
            m_document->addStep(t.start, step, cands);
        }
        if (t.best)
            m_tree->setBest(t.start, *t.best);
        std::vector<logic::CanonicalKey> visited;
        for (const auto& p : t.path)
            visited.push_back(logic::canonicalKey(p));
        m_lattice->setSearchPath(t.start, visited);
    }
    refreshPlausible();
    logic::PredicateSet names = logic::PredicateSet::fromNames(run.predicateNames);
    m_inspector->setContext(
        names, options,
        [this](const logic::CanonicalKey& k) -> std::optional<search::CandidateEvaluation> {
            if (auto row = m_results->rowOf(k))
                return *m_results->at(*row);
            return std::nullopt;
        });
    m_controller->adoptResult(run);
    // Without an open experiment the panel would show defaults that have nothing to do with
    // the run: it shows the run's own settings instead.
    if (m_controller->experimentPath().isEmpty()) {
        try {
            // Its relative paths (a map, a plugin, a Python module's folder) are relative to the
            // experiment file it read, when that is known and still there.
            const bool fileKnown = !run.experimentFile.empty() &&
                                   QFileInfo::exists(QString::fromStdString(run.experimentFile));
            const Experiment ex = parseExperiment(
                run.experiment.dump(), fileKnown ? run.experimentFile : std::string("run.json"));
            m_experimentPanel->setExperiment(
                ex, tr("settings of %1 (open the experiment file to run it)").arg(source));
            m_statesPanel->resetDistribution(ex);
        } catch (const std::exception&) {
            // A run from an older file format: the panel keeps what it shows.
        }
    }
    setWindowTitle(tr("ltlens — %1").arg(source));
    m_summary->showRun(run, false);
    if (run.answer.best)
        selectKey(run.answer.best->key);
}

void MainWindow::connectFollower()
{
    connect(m_follower, &StoreFollower::changed, this, [this](const store::RunResult& run) {
        // The user's selection survives the refresh.
        const auto selected = m_document->selectedKey();
        showRun(run, m_followedSource);
        if (selected)
            selectKey(*selected);
        statusBar()->showMessage(tr("Following run %1: %2 candidates, %3 searches so far")
                                     .arg(m_follower->run())
                                     .arg(run.evaluations.size())
                                     .arg(run.searches.size()));
    });
    connect(m_follower, &StoreFollower::ended, this, [this](const QString& status) {
        statusBar()->showMessage(tr("The followed run has ended (%1)").arg(status));
    });
    connect(m_follower, &StoreFollower::failed, this, [this](const QString& message) {
        statusBar()->showMessage(tr("Stopped following the run: %1").arg(message));
    });
}

void MainWindow::onExperimentLoaded()
{
    m_loading = false;
    m_follower->stop();
    const Experiment& ex = m_controller->experiment();
    const auto space = m_controller->space();
    const auto setup = m_controller->setup();
    m_experimentPanel->setExperiment(ex, m_controller->experimentPath());
    RunDocument::Frame frame;
    frame.space = space;
    frame.names = ex.predicates.names();
    if (setup->targetSpec)
        frame.target = logic::canonicalKey(*setup->targetSpec);
    frame.nearTieTolerance = ex.evaluation.nearTieTolerance;
    frame.rankByReplicateMean = ex.search.strategy == SearchStrategy::Racing;
    m_document->reset(std::move(frame));
    m_inspector->setContext(ex.predicates, ex.spaceOptions(), [this](const logic::CanonicalKey& k) {
        return m_controller->evaluation(k);
    });
    m_statesPanel->clear(tr("Select a candidate to see its states."));
    m_summary->showExperiment(ex, space->classCount(), space->stringCount(),
                              setup->targetDescription);
    setWindowTitle(tr("ltlens — %1").arg(QString::fromStdString(ex.name)));
    QString opened = tr("Opened %1 (set-up %2 s)")
                         .arg(m_controller->experimentPath())
                         .arg(setup->setupSeconds, 0, 'f', 2);
    if (setup->uniformTarget)
        opened += tr("; warning: the target policy is uniform in (nearly) every state, so wKL "
                     "cannot rank candidates with it");
    statusBar()->showMessage(opened);
    m_lastError.clear();
    setRunning(false);
    if (setup->targetSpec)
        selectCandidate(*setup->targetSpec);
}

void MainWindow::startSearch()
{
    if (!m_controller->isReady() || m_controller->isBusy())
        return;
    m_document->clearSearches();
    const auto& s = m_controller->experiment().search;
    m_controller->startSearch(s.starts, s.seed);
}

void MainWindow::startScreen()
{
    if (!m_controller->isReady() || m_controller->isBusy())
        return;
    m_controller->startScreen();
}

TrainTargetDialog* MainWindow::openTrainTarget()
{
    if (!m_controller->isReady())
        return nullptr;
    const Experiment& ex = m_controller->experiment();
    QString spec;
    if (m_inspector->current())
        spec = QString::fromStdString(
            logic::canonicalString(*m_inspector->current(), ex.predicates.names()));
    if (spec.isEmpty() && ex.target.spec)
        spec = QString::fromStdString(*ex.target.spec);
    auto* dialog = new TrainTargetDialog(ex, spec, this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    connect(dialog, &TrainTargetDialog::openAsTarget, this,
            [this](const QString& file) { openPolicy(file); });
    dialog->show();
    return dialog;
}

void MainWindow::startExhaustive()
{
    if (!m_controller->isReady() || m_controller->isBusy())
        return;
    m_controller->startExhaustive();
}

void MainWindow::startLandscape()
{
    if (!m_controller->isReady() || m_controller->isBusy())
        return;
    m_controller->startLandscape();
}

void MainWindow::cancelRun()
{
    m_controller->cancel();
    m_pauseAction->setChecked(false);
    // Cancel stops the selected candidate's breakdown too.
    if (m_document->selected() && !showsSelectedStates() &&
        !m_statesPanel->expectedSpec().isEmpty())
        m_statesPanel->showCancelled();
}

void MainWindow::onEvaluation(int start, const search::CandidateEvaluation& e, bool cached)
{
    ++m_runDone;
    m_runTraining.erase(QString::fromStdString(e.spec));
    // A race's judgements (start -1) finish the rows their trainings opened; they add none.
    if (start >= 0 || !cached)
        m_jobs->model()->finished(-1, start, e, cached);
    showEvaluation(e);
}

void MainWindow::refreshPlausible()
{
    m_plausiblePending = false;
    std::vector<logic::CanonicalKey> keys;
    for (const auto& m : m_results->plausible().members)
        keys.push_back(m.evaluation.key);
    m_lattice->setPlausible(keys);
    m_tree->setPlausible(keys);
}

void MainWindow::showEvaluation(const search::CandidateEvaluation& e)
{
    m_document->addEvaluation(e);
    // Once per flush, not per evaluation: the set is recomputed over every row.
    if (!m_plausiblePending) {
        m_plausiblePending = true;
        defer([this] { refreshPlausible(); });
    }
    if (m_document->selectedKey() == e.key)
        m_inspector->refresh(m_results->rankOf(e.key));
}

void MainWindow::onStep(int start, const search::StepRecord& step,
                        const std::vector<search::CandidateEvaluation>& c)
{
    m_document->addStep(start, step, c);
}

void MainWindow::defer(std::function<void()> update)
{
    m_deferred.push_back(std::move(update));
    if (!m_flushTimer->isActive())
        m_flushTimer->start();
}

void MainWindow::flushDeferred()
{
    m_flushTimer->stop();
    auto pending = std::move(m_deferred);
    m_deferred.clear();
    for (auto& update : pending)
        update();
}

void MainWindow::onRunFinished(bool cancelled, double seconds)
{
    flushDeferred();
    setRunning(false);
    m_pauseAction->setChecked(false);
    m_jobs->model()->cancelUnfinished();
    const auto run = m_controller->result();
    // The search's strategy says whether the answer is the optimum or the best of some starts.
    const QString strategy = QString::fromStdString(run.strategy);
    // A failed run ends as a cancelled one; its error stays in the status bar.
    const QString error = std::exchange(m_runError, QString());
    statusBar()->showMessage(
        !error.isEmpty() ? tr("Failed after %1 s: %2").arg(seconds, 0, 'f', 1).arg(error)
        : cancelled      ? tr("Cancelled after %1 s").arg(seconds, 0, 'f', 1)
                         : (strategy.isEmpty()
                                ? tr("Finished in %1 s").arg(seconds, 0, 'f', 1)
                                : tr("Finished in %1 s; %2").arg(seconds, 0, 'f', 1).arg(strategy)));
    if (!cancelled && !run.raceRounds.empty()) {
        // The table showed every scoring of the race as it came; it ends with the finalists,
        // which the answer and the plausible set are made of.
        m_results->clear();
        for (const auto& e : run.evaluations)
            showEvaluation(e);
        flushDeferred();
    }
    updateSummary();
    if (!cancelled && run.answer.best)
        selectKey(run.answer.best->key);
}

void MainWindow::updateSummary()
{
    m_summary->showRun(m_controller->result());
}

bool MainWindow::showsSelectedStates() const
{
    const auto selected = m_document->selectedKey();
    return selected && m_statesPanel->shownKey() == selected;
}

void MainWindow::selectKey(const logic::CanonicalKey& key)
{
    if (auto e = m_controller->evaluation(key)) {
        selectCandidate(e->canonical);
        return;
    }
    if (const auto* space = m_lattice->space())
        if (auto idx = space->classIndex(key))
            selectCandidate(space->classes()[static_cast<size_t>(*idx)].canonical);
}

void MainWindow::selectCandidate(const logic::Explanation& e)
{
    const auto key = logic::canonicalKey(e);
    m_document->select(e);
    if (!m_controller->isReady() || m_statesPanel->shownKey() == key)
        return;
    m_statesPanel->expect(e);
    m_controller->requestBreakdown(e);
}

void MainWindow::onBreakdown(const logic::CanonicalKey& key,
                             std::shared_ptr<const search::StateBreakdown> b)
{
    if (m_document->selectedKey() == key)
        m_statesPanel->show(key, std::move(b));
}

void MainWindow::updateStatus()
{
    // Idle, a bar would read as a run at 0% (nothing open) or 100%; it shows only while work runs.
    m_progress->setVisible(m_controller->isBusy());
    if (!m_controller->isBusy()) {
        m_statusLabel->clear();
        return;
    }
    const double elapsed = m_runClock.elapsed() / 1000.0;
    // Candidates done, counting the running trainings' fractions: with RL candidates one takes a
    // minute, and the first ETA should not wait for it.
    double done = m_runDone;
    for (const auto& [spec, fraction] : m_runTraining)
        done += fraction;
    const auto etaText = [&](double total) {
        return done > 0.0 ? widgets::formatDuration(elapsed * std::max(0.0, total - done) / done)
                          : tr("unknown");
    };
    if (m_runTotal > 0) {
        m_progress->setRange(0, m_runTotal);
        m_progress->setValue(std::min(m_runDone, m_runTotal));
        m_statusLabel->setText(tr("%1 / %2 — elapsed %3, ETA %4")
                                   .arg(m_runDone)
                                   .arg(m_runTotal)
                                   .arg(widgets::formatDuration(elapsed), etaText(m_runTotal)));
        return;
    }
    m_progress->setRange(0, 0); // busy indicator: a search's length is not known in advance
    QString text =
        tr("%1 candidates — elapsed %2").arg(m_runDone).arg(widgets::formatDuration(elapsed));
    // A multi-start search: its finished starts' candidates per start for the ones still to end.
    const int starts = m_controller->experiment().search.starts;
    if (m_startsFinished > 0 && m_startsFinished < starts &&
        m_controller->experiment().search.strategy == SearchStrategy::Paper)
        text += tr(", ETA about %1")
                    .arg(etaText(static_cast<double>(m_runDone) * starts / m_startsFinished));
    m_statusLabel->setText(text);
}

void MainWindow::setRunning(bool running)
{
    const bool ready = m_controller->isReady();
    m_searchAction->setEnabled(ready && !running);
    m_exhaustiveAction->setEnabled(ready && !running);
    m_landscapeAction->setEnabled(ready && !running);
    m_screenAction->setEnabled(ready && !running);
    m_trainTargetAction->setEnabled(ready);
    m_pauseAction->setEnabled(running);
    m_cancelAction->setEnabled(running);
}

bool MainWindow::exportStates(const QString& file)
{
    try {
        if (!showsSelectedStates())
            throw InputError("no states are shown: select an evaluated candidate first");
        m_statesPanel->exportCsv(file);
        statusBar()->showMessage(
            tr("Exported the states of %1 to %2").arg(m_statesPanel->expectedSpec(), file), 4000);
        return true;
    } catch (const std::exception& e) {
        m_lastError = QString::fromStdString(e.what());
        return false;
    }
}

bool MainWindow::exportTable(const QString& file)
{
    try {
        const auto run = m_controller->result();
        std::string text;
        if (file.endsWith(".csv"))
            text = store::evaluationsCsv(run);
        else if (file.endsWith(".md"))
            text = store::tableMarkdown(run);
        else if (file.endsWith(".tex"))
            text = store::tableLatex(run);
        else if (file.endsWith(".json"))
            text = store::toResultsJson(run).dump(2) + "\n";
        else
            throw InputError(file.toStdString() +
                             ": unknown export format (use .csv, .md, .tex or .json)");
        writeFileAtomically(file.toStdString(), text);
        statusBar()->showMessage(tr("Exported %1").arg(file), 4000);
        return true;
    } catch (const std::exception& e) {
        m_lastError = QString::fromStdString(e.what());
        return false;
    }
}

void MainWindow::showEvent(QShowEvent* event)
{
    QMainWindow::showEvent(event);
    if (m_shown)
        return;
    m_shown = true;
    // Dock sizes only take once the window has its geometry; a saved layout keeps its own.
    // The first layout passes after show still move the separators, so the sizes are set once
    // the window has settled.
    if (!m_restoredLayout)
        QTimer::singleShot(150, this, [this] { m_defaultSizes(); });
}

void MainWindow::resetLayout()
{
    restoreState(m_defaultState);
    for (auto* dock : findChildren<QDockWidget*>()) {
        dock->setFloating(false);
        dock->show();
    }
    m_defaultSizes();
}

void MainWindow::setDarkPalette(bool dark)
{
    m_dark = dark;
    qApp->setStyle(QStyleFactory::create("Fusion"));
    qApp->setPalette(dark ? darkPaletteValues() : qApp->style()->standardPalette());
    if (m_darkAction && m_darkAction->isChecked() != dark)
        m_darkAction->setChecked(dark);
    for (auto* plot : findChildren<QCustomPlot*>()) {
        plot->setPalette(qApp->palette());
        widgets::stylePlot(plot);
        plot->replot();
    }
    QSettings().setValue("view/dark", dark);
}

void MainWindow::showError(const QString& title, const QString& message, bool interactive,
                           const QString& details)
{
    m_lastError = message;
    statusBar()->showMessage(message);
    if (!interactive)
        return;
    QMessageBox box(QMessageBox::Warning, title, message, QMessageBox::Ok, this);
    box.setDetailedText(details);
    box.exec();
}

void MainWindow::addRecent(const QString& path)
{
    QSettings settings;
    QStringList recent = settings.value("recent").toStringList();
    const QString abs = QFileInfo(path).absoluteFilePath();
    recent.removeAll(abs);
    recent.prepend(abs);
    while (recent.size() > 8)
        recent.removeLast();
    settings.setValue("recent", recent);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu()
{
    if (!m_recentMenu)
        return;
    m_recentMenu->clear();
    for (const QString& p : QSettings().value("recent").toStringList())
        m_recentMenu->addAction(p, this, [this, p] { openAny(p); });
    m_recentMenu->setEnabled(!m_recentMenu->isEmpty());
}

void MainWindow::openAny(const QString& path)
{
    if (path.endsWith(".db") || store::isSqliteFile(path.toStdString()))
        openStore(path);
    else if (path.endsWith(".pt") || path.endsWith(".ltp"))
        openPolicy(path);
    else
        openExperiment(path);
}

bool MainWindow::waitUntilIdle(int timeoutMs)
{
    waitForEvents([this] { return !m_loading && !m_controller->isBusy(); }, timeoutMs);
    QApplication::processEvents();
    return !m_loading && !m_controller->isBusy();
}

// View options beyond the dock layout: table filters and sort orders, splitter positions.
void MainWindow::saveViewOptions(QSettings& settings) const
{
    settings.setValue("view/verdictFilter", m_verdictFilter->currentIndex());
    settings.setValue("view/resultsFilter", m_resultsFilter->text());
    const auto* results = m_resultsTable->horizontalHeader();
    settings.setValue("view/resultsSort",
                      QList<QVariant>{results->sortIndicatorSection(),
                                      static_cast<int>(results->sortIndicatorOrder())});
    const auto* states = m_statesPanel->table()->horizontalHeader();
    settings.setValue("view/statesSort",
                      QList<QVariant>{states->sortIndicatorSection(),
                                      static_cast<int>(states->sortIndicatorOrder())});
    for (const auto* split : findChildren<QSplitter*>())
        if (!split->objectName().isEmpty())
            settings.setValue("view/" + split->objectName(), split->saveState());
}

void MainWindow::restoreViewOptions(const QSettings& settings)
{
    m_verdictFilter->setCurrentIndex(settings.value("view/verdictFilter", 0).toInt());
    m_resultsFilter->setText(settings.value("view/resultsFilter").toString());
    auto sortOf = [&](const QString& key, QTableView* table) {
        const auto v = settings.value(key).toList();
        if (v.size() == 2)
            table->sortByColumn(v[0].toInt(), static_cast<Qt::SortOrder>(v[1].toInt()));
    };
    sortOf("view/resultsSort", m_resultsTable);
    sortOf("view/statesSort", m_statesPanel->table());
    for (auto* split : findChildren<QSplitter*>())
        if (!split->objectName().isEmpty() && settings.contains("view/" + split->objectName()))
            split->restoreState(settings.value("view/" + split->objectName()).toByteArray());
}

void MainWindow::closeEvent(QCloseEvent* event)
{
    m_controller->cancel();
    QSettings settings;
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState());
    saveViewOptions(settings);
    QMainWindow::closeEvent(event);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event)
{
    if (event->mimeData()->hasUrls())
        event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event)
{
    for (const QUrl& url : event->mimeData()->urls())
        if (url.isLocalFile())
            openAny(url.toLocalFile());
    event->acceptProposedAction();
}

} // namespace ltlens::gui
