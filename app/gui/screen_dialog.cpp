#include "screen_dialog.h"

#include "table_items.h"

#include <QDialogButtonBox>
#include <QHeaderView>
#include <QLabel>
#include <QTableWidget>
#include <QVBoxLayout>

namespace ltlens::gui {

namespace {

QString share(double v)
{
    return QString::number(v, 'f', 3);
}

} // namespace

ScreenDialog::ScreenDialog(const std::vector<search::ScreenRow>& rows,
                           const std::vector<logic::Explanation>& formulas, const QString& how,
                           QWidget* parent)
    : QDialog(parent)
    , m_table(makeTable(static_cast<int>(rows.size()),
                        {tr("Rank"), tr("Lift"), tr("Target"), tr("Random policy"), tr("Literals"),
                         tr("Explanation")},
                        this))
    , m_formulas(formulas)
{
    setObjectName("screen");
    setWindowTitle(tr("Screen: %1 classes by behavioural fidelity").arg(rows.size()));
    for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
        const auto& row = rows[static_cast<size_t>(r)];
        m_table->setItem(r, 0, new NumberItem(QString::number(r + 1), r + 1));
        m_table->setItem(r, 1, new NumberItem(share(row.lift()), row.lift()));
        m_table->setItem(r, 2,
                         new NumberItem(share(row.targetSatisfaction), row.targetSatisfaction));
        m_table->setItem(r, 3,
                         new NumberItem(share(row.uniformSatisfaction), row.uniformSatisfaction));
        m_table->setItem(r, 4, new NumberItem(QString::number(row.literals), row.literals));
        auto* spec = new QTableWidgetItem(QString::fromStdString(row.spec));
        spec->setData(Qt::UserRole, r); // the row's formula, whatever the sort order
        m_table->setItem(r, 5, spec);
    }
    m_table->setSortingEnabled(true);
    m_table->sortByColumn(0, Qt::AscendingOrder); // by rank, as screened
    m_table->resizeColumnsToContents();
    connect(m_table, &QTableWidget::cellDoubleClicked, this, [this](int row, int) {
        const int k = m_table->item(row, 5)->data(Qt::UserRole).toInt();
        if (k >= 0 && k < static_cast<int>(m_formulas.size()))
            emit candidateChosen(m_formulas[static_cast<size_t>(k)]);
    });

    auto* note = new QLabel(
        tr("How often the target's episodes satisfy each formula, against a uniform random "
           "policy's (%1). A formula with a high lift describes what the target does that "
           "chance does not; nothing was trained. Double-click a row to inspect it.")
            .arg(how));
    note->setWordWrap(true);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, this);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(note);
    layout->addWidget(m_table, 1);
    layout->addWidget(buttons);
    resize(900, 600);
}

} // namespace ltlens::gui
