#include "main_window.h"

#include "experiment/experiment.h"
#include "logic/space.h"
#include "space_table_model.h"
#include "util/errors.h"

#include <QAction>
#include <QFileDialog>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QMessageBox>
#include <QSortFilterProxyModel>
#include <QStatusBar>
#include <QTableView>
#include <QVBoxLayout>

namespace ltlens::gui {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent)
{
    setWindowTitle(tr("ltlens"));
    auto* central = new QWidget(this);
    auto* layout = new QVBoxLayout(central);
    m_summary = new QLabel(tr("Open an experiment (File > Open experiment)."), central);
    m_summary->setWordWrap(true);
    auto* filter = new QLineEdit(central);
    filter->setPlaceholderText(tr("Find a formula..."));
    filter->setClearButtonEnabled(true);
    m_model = new widgets::SpaceTableModel(this);
    m_proxy = new QSortFilterProxyModel(this);
    m_proxy->setSourceModel(m_model);
    m_proxy->setFilterCaseSensitivity(Qt::CaseInsensitive);
    m_proxy->setFilterKeyColumn(widgets::SpaceTableModel::Reference);
    m_table = new QTableView(central);
    m_table->setModel(m_proxy);
    m_table->setSortingEnabled(true);
    m_table->sortByColumn(widgets::SpaceTableModel::Index, Qt::AscendingOrder);
    m_table->setAlternatingRowColors(true);
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_table->verticalHeader()->hide();
    m_table->horizontalHeader()->setSectionResizeMode(widgets::SpaceTableModel::Formula, QHeaderView::Stretch);
    connect(filter, &QLineEdit::textChanged, m_proxy, &QSortFilterProxyModel::setFilterFixedString);
    layout->addWidget(m_summary);
    layout->addWidget(filter);
    layout->addWidget(m_table);
    setCentralWidget(central);
    createMenus();
    statusBar()->showMessage(tr("Ready"));
    resize(1100, 720);
}

MainWindow::~MainWindow() = default;

void MainWindow::createMenus()
{
    auto* file = menuBar()->addMenu(tr("&File"));
    auto* open = file->addAction(tr("&Open experiment..."));
    open->setShortcut(QKeySequence::Open);
    connect(open, &QAction::triggered, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Open experiment"), {},
                                                          tr("Experiments (*.json)"));
        if (!path.isEmpty())
            openExperiment(path);
    });
    file->addSeparator();
    auto* quit = file->addAction(tr("&Quit"));
    quit->setShortcut(QKeySequence::Quit);
    connect(quit, &QAction::triggered, this, &QWidget::close);
}

bool MainWindow::openExperiment(const QString& path, bool interactive)
{
    try {
        const Experiment ex = loadExperiment(path.toStdString());
        auto space = std::make_shared<logic::ExplanationSpace>(ex.spaceOptions(), ex.predicates.names());
        m_model->setSpace(space);
        m_table->resizeColumnsToContents();
        m_summary->setText(tr("<b>%1</b> — %2 predicates, %3 bit vectors, %4 reference strings, "
                              "<b>%5 canonical candidates</b>")
                               .arg(QString::fromStdString(ex.name))
                               .arg(ex.predicates.size())
                               .arg(space->bitVectorCount())
                               .arg(space->stringCount())
                               .arg(space->classCount()));
        setWindowTitle(tr("ltlens — %1").arg(QString::fromStdString(ex.name)));
        statusBar()->showMessage(tr("Opened %1").arg(path));
        m_lastError.clear();
        return true;
    } catch (const std::exception& e) {
        m_lastError = QString::fromStdString(e.what());
        if (interactive)
            QMessageBox::warning(this, tr("Cannot open experiment"), m_lastError);
        statusBar()->showMessage(m_lastError);
        return false;
    }
}

} // namespace ltlens::gui
