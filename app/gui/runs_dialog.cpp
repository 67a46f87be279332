#include "runs_dialog.h"

#include <algorithm>

#include <QDialogButtonBox>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

namespace ltlens::gui {

RunsDialog::RunsDialog(const QString& storeName, const std::vector<store::RunSummary>& runs,
                       QWidget* parent)
    : QDialog(parent)
    , m_table(new QTableWidget(static_cast<int>(runs.size()), 8, this))
{
    setWindowTitle(tr("Runs in %1").arg(storeName));
    m_table->setHorizontalHeaderLabels({tr("Run"), tr("Command"), tr("Status"), tr("Started (UTC)"),
                                        tr("Experiment"), tr("Candidates"), tr("Wall [s]"),
                                        tr("Best (wKL or gap)")});
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_table->setSelectionMode(QAbstractItemView::ExtendedSelection);
    m_table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    m_table->verticalHeader()->hide();
    m_table->horizontalHeader()->setStretchLastSection(true);
    for (int row = 0; row < static_cast<int>(runs.size()); ++row) {
        const auto& r = runs[static_cast<size_t>(row)];
        auto number = [](double v, int decimals) {
            auto* item = new QTableWidgetItem(QString::number(v, 'f', decimals));
            item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
            return item;
        };
        auto* id = number(static_cast<double>(r.id), 0);
        id->setData(Qt::UserRole, QVariant::fromValue<qlonglong>(r.id));
        m_table->setItem(row, 0, id);
        m_table->setItem(row, 1, new QTableWidgetItem(QString::fromStdString(r.command)));
        m_table->setItem(row, 2,
                         new QTableWidgetItem(QString::fromUtf8(store::toString(r.status))));
        m_table->setItem(row, 3, new QTableWidgetItem(QString::fromStdString(r.started)));
        m_table->setItem(row, 4, new QTableWidgetItem(QString::fromStdString(r.experimentName)));
        m_table->setItem(row, 5, number(r.evaluations, 0));
        m_table->setItem(row, 6, number(r.wallSeconds, 1));
        const QString best = r.best.empty() ? QStringLiteral("-")
                                            : QStringLiteral("%1 (%2)")
                                                  .arg(QString::fromStdString(r.best))
                                                  .arg(r.bestWkl, 0, 'e', 2);
        m_table->setItem(row, 7, new QTableWidgetItem(best));
    }
    m_table->resizeColumnsToContents();
    if (!runs.empty())
        m_table->selectRow(static_cast<int>(runs.size()) - 1); // the newest

    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Open | QDialogButtonBox::Cancel, this);
    auto* open = buttons->button(QDialogButtonBox::Open);
    auto* compare = buttons->addButton(tr("&Compare"), QDialogButtonBox::ActionRole);
    compare->setObjectName("compareRuns");
    compare->setToolTip(tr("Show the selected runs side by side (select two or more)"));
    const auto updateButtons = [this, open, compare] {
        const auto chosen = selectedRuns().size();
        open->setEnabled(chosen == 1);
        compare->setEnabled(chosen >= 2);
    };
    updateButtons();
    connect(m_table->selectionModel(), &QItemSelectionModel::selectionChanged, this, updateButtons);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(compare, &QPushButton::clicked, this, [this] {
        m_compare = true;
        accept();
    });
    connect(m_table, &QTableWidget::cellDoubleClicked, this, &QDialog::accept);

    auto* layout = new QVBoxLayout(this);
    auto* hint =
        new QLabel(runs.empty() ? tr("No runs yet: searches you start now are stored here.")
                                : tr("Pick a run to browse, or select several (Ctrl or Shift) and "
                                     "Compare them. Searches you start now are stored here too."),
                   this);
    hint->setWordWrap(true);
    layout->addWidget(hint);
    layout->addWidget(m_table);
    layout->addWidget(buttons);
    resize(900, 360);
}

std::int64_t RunsDialog::selectedRun() const
{
    const auto rows = m_table->selectionModel()->selectedRows();
    if (rows.isEmpty())
        return 0;
    return m_table->item(rows.front().row(), 0)->data(Qt::UserRole).toLongLong();
}

std::vector<std::int64_t> RunsDialog::selectedRuns() const
{
    std::vector<std::int64_t> out;
    auto rows = m_table->selectionModel()->selectedRows();
    std::sort(rows.begin(), rows.end(),
              [](const QModelIndex& a, const QModelIndex& b) { return a.row() < b.row(); });
    for (const auto& r : rows)
        out.push_back(m_table->item(r.row(), 0)->data(Qt::UserRole).toLongLong());
    return out;
}

} // namespace ltlens::gui
