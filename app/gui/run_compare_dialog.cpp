#include "run_compare_dialog.h"

#include "logic/printers.h"
#include "search/replicate_statistics.h"
#include "store/run_compare.h"
#include "table_items.h"

#include <cmath>

#include <QApplication>
#include <QClipboard>
#include <QDialogButtonBox>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>

namespace ltlens::gui {

namespace {

QString sci(double v)
{
    return std::isnan(v) ? QStringLiteral("-") : QString::number(v, 'e', 3);
}

QString runName(std::int64_t id)
{
    return QObject::tr("Run %1").arg(id);
}

QString answerText(const store::RunResult& run)
{
    return run.answer.best ? QString::fromStdString(
                                 logic::toUnicode(run.answer.best->canonical, run.predicateNames))
                           : QObject::tr("none passed the filter");
}

// "mean ± s.e. (n)" under the replicate rule, else the answer's wKL.
QString answerWkl(const store::RunResult& run)
{
    if (!run.answer.best)
        return QStringLiteral("-");
    const auto summary = search::replicateSummary(*run.answer.best);
    if (run.answer.plausible.rule == search::PlausibleRule::Replicates && summary.hasSpread())
        return QStringLiteral("%1 ± %2 (%3)")
            .arg(sci(summary.mean), QString::number(summary.standardError, 'e', 1))
            .arg(summary.count);
    return sci(run.answer.best->rankedScore());
}

QString searchedPercent(const store::RunResult& run)
{
    return QString::number(100.0 * static_cast<double>(run.evaluations.size()) /
                               std::max(1, run.spaceClasses),
                           'f', 2);
}

} // namespace

RunCompareDialog::RunCompareDialog(const QString& storeName, const std::vector<std::int64_t>& ids,
                                   const std::vector<store::RunResult>& runs, const QString& note,
                                   QWidget* parent)
    : QDialog(parent)
    , m_runs(makeTable(static_cast<int>(runs.size()),
                       {tr("Run"), tr("Explanation"),
                        QString::fromStdString(store::scoreHeading(runs)), tr("Searched specs [%]"),
                        tr("Plausible"), tr("Strategy"), tr("Settings that differ from the first")},
                       this))
    , m_pairs(makeTable(0,
                        {tr("Runs"), tr("Common candidates"), tr("Kendall's tau"),
                         tr("max |wKL diff.|"), tr("mean |wKL diff.|"),
                         tr("Answers in each other's plausible sets")},
                        this))
    , m_candidates(nullptr)
{
    setObjectName("runCompare");
    QStringList runList;
    for (const auto id : ids)
        runList << QString::number(id);
    setWindowTitle(tr("Runs %1 of %2 side by side").arg(runList.join(", "), storeName));
    QStringList candidateHeaders{tr("Candidate")};
    for (const auto id : ids)
        candidateHeaders << runName(id);
    candidateHeaders << tr("Mean") << tr("Spread");
    m_candidates = makeTable(0, candidateHeaders, this);
    fillRuns(ids, runs);
    fillPairs(ids, runs);
    fillCandidates(ids, runs);

    // One view, top to bottom: the runs, how each pair agrees, then every candidate (the long
    // list, which takes the room that is left).
    auto* sections = new QSplitter(Qt::Vertical, this);
    const auto section = [&](const QString& title, QTableWidget* table, bool fitRows) {
        auto* box = new QWidget(sections);
        auto* v = new QVBoxLayout(box);
        v->setContentsMargins(0, 4, 0, 0);
        auto* heading = new QLabel(QStringLiteral("<b>%1</b>").arg(title), box);
        v->addWidget(heading);
        v->addWidget(table);
        if (fitRows) {
            int height = table->horizontalHeader()->height() + 2 * table->frameWidth();
            for (int row = 0; row < table->rowCount(); ++row)
                height += table->rowHeight(row);
            table->setMaximumHeight(height + 2);
            table->setVerticalScrollBarPolicy(Qt::ScrollBarAsNeeded);
        }
        sections->addWidget(box);
    };
    section(tr("Runs"), m_runs, true);
    section(tr("Agreement of each pair"), m_pairs, true);
    section(tr("Every candidate, by mean wKL (bold: in that run's plausible set)"), m_candidates,
            false);
    sections->setStretchFactor(2, 1);

    auto* layout = new QVBoxLayout(this);
    const std::string experiment =
        runs.empty() ? std::string() : runs.front().experiment.value("name", "");
    auto* summary = new QLabel(
        tr("%1 runs of %2. A run's plausible set holds the candidates not significantly worse "
           "than its best; Kendall's tau compares two runs' rankings of the candidates both "
           "evaluated.")
            .arg(runs.size())
            .arg(QString::fromStdString(experiment)),
        this);
    summary->setWordWrap(true);
    layout->addWidget(summary);
    if (!note.isEmpty()) {
        auto* warning = new QLabel(note, this);
        warning->setObjectName("compareWarning");
        warning->setWordWrap(true);
        warning->setStyleSheet("color: #b35900");
        layout->addWidget(warning);
    }
    layout->addWidget(sections, 1);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, this);
    auto* copy = buttons->addButton(tr("Copy table"), QDialogButtonBox::ActionRole);
    copy->setToolTip(tr("Copy the runs table as Markdown, one row per run"));
    connect(copy, &QPushButton::clicked, this,
            [this] { QApplication::clipboard()->setText(runsMarkdown()); });
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    layout->addWidget(buttons);
    resize(1100, 680);
}

void RunCompareDialog::fillRuns(const std::vector<std::int64_t>& ids,
                                const std::vector<store::RunResult>& runs)
{
    for (int row = 0; row < static_cast<int>(runs.size()); ++row) {
        const auto& run = runs[static_cast<size_t>(row)];
        m_runs->setItem(row, 0,
                        new NumberItem(QString::number(ids[static_cast<size_t>(row)]),
                                       static_cast<double>(ids[static_cast<size_t>(row)])));
        m_runs->setItem(row, 1, new QTableWidgetItem(answerText(run)));
        m_runs->setItem(row, 2,
                        new NumberItem(answerWkl(run), run.answer.best
                                                           ? run.answer.best->rankedScore()
                                                           : std::nan("")));
        m_runs->setItem(
            row, 3,
            new NumberItem(searchedPercent(run), static_cast<double>(run.evaluations.size())));
        const auto plausible = store::plausibleSet(run).size();
        auto* members = new NumberItem(QString::number(plausible), static_cast<double>(plausible));
        QStringList names;
        for (const auto& m : run.answer.plausible.members)
            names << QString::fromStdString(m.evaluation.spec);
        members->setToolTip(names.join('\n'));
        m_runs->setItem(row, 4, members);
        m_runs->setItem(row, 5,
                        new QTableWidgetItem(QString::fromStdString(store::strategySummary(run))));
        QStringList differs;
        for (const auto& d : store::settingDifferences(runs.front(), run))
            differs << QString::fromStdString(d);
        auto* settings = new QTableWidgetItem(row == 0            ? tr("(the first run)")
                                              : differs.isEmpty() ? tr("none")
                                                                  : differs.join("; "));
        settings->setToolTip(differs.join('\n'));
        m_runs->setItem(row, 6, settings);
    }
    m_runs->resizeColumnsToContents();
}

void RunCompareDialog::fillPairs(const std::vector<std::int64_t>& ids,
                                 const std::vector<store::RunResult>& runs)
{
    const auto comparison = store::compareRuns(runs);
    m_pairs->setRowCount(static_cast<int>(comparison.pairs.size()));
    for (int row = 0; row < static_cast<int>(comparison.pairs.size()); ++row) {
        const auto& p = comparison.pairs[static_cast<size_t>(row)];
        m_pairs->setItem(row, 0,
                         new QTableWidgetItem(tr("%1 – %2")
                                                  .arg(ids[static_cast<size_t>(p.first)])
                                                  .arg(ids[static_cast<size_t>(p.second)])));
        m_pairs->setItem(row, 1, new NumberItem(QString::number(p.common), p.common));
        m_pairs->setItem(
            row, 2,
            new NumberItem(std::isnan(p.tau) ? QStringLiteral("-") : QString::number(p.tau, 'f', 3),
                           p.tau));
        m_pairs->setItem(row, 3, new NumberItem(sci(p.maxDifference), p.maxDifference));
        m_pairs->setItem(row, 4, new NumberItem(sci(p.meanDifference), p.meanDifference));
        const QString both = p.firstInSecond && p.secondInFirst ? tr("both")
                             : p.firstInSecond                  ? tr("first's in second's")
                             : p.secondInFirst                  ? tr("second's in first's")
                                                                : tr("neither");
        m_pairs->setItem(row, 5, new QTableWidgetItem(both));
    }
    m_pairs->resizeColumnsToContents();
}

void RunCompareDialog::fillCandidates(const std::vector<std::int64_t>& ids,
                                      const std::vector<store::RunResult>& runs)
{
    const auto across = store::candidatesAcrossRuns(runs);
    const auto& names = runs.front().predicateNames;
    m_candidates->setRowCount(static_cast<int>(across.size()));
    const int n = static_cast<int>(runs.size());
    for (int row = 0; row < static_cast<int>(across.size()); ++row) {
        const auto& c = across[static_cast<size_t>(row)];
        auto* formula =
            new QTableWidgetItem(QString::fromStdString(logic::toUnicode(c.canonical, names)));
        formula->setToolTip(QString::fromStdString(c.spec));
        m_candidates->setItem(row, 0, formula);
        for (int r = 0; r < n; ++r) {
            const double w = c.wkl[static_cast<size_t>(r)];
            auto* item = new NumberItem(sci(w), w);
            if (c.plausible[static_cast<size_t>(r)]) {
                QFont bold = item->font();
                bold.setBold(true);
                item->setFont(bold);
                item->setToolTip(
                    tr("in the plausible set of run %1").arg(ids[static_cast<size_t>(r)]));
            } else if (std::isnan(w)) {
                item->setToolTip(tr("run %1 did not evaluate it").arg(ids[static_cast<size_t>(r)]));
            }
            m_candidates->setItem(row, 1 + r, item);
        }
        m_candidates->setItem(row, 1 + n, new NumberItem(sci(c.meanWkl), c.meanWkl));
        m_candidates->setItem(row, 2 + n, new NumberItem(sci(c.spread), c.spread));
    }
    m_candidates->setSortingEnabled(true);
    m_candidates->sortByColumn(n + 1, Qt::AscendingOrder); // by mean wKL
    m_candidates->resizeColumnsToContents();
    m_candidates->horizontalHeader()->setStretchLastSection(false);
    m_candidates->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
}

QString RunCompareDialog::runsMarkdown() const
{
    QString out = QStringLiteral("| Run | Explanation | %1 | Searched specs [%] | Plausible "
                                 "| Settings |\n|---|---|---|---|---|---|\n")
                      .arg(m_runs->horizontalHeaderItem(2)->text());
    for (int row = 0; row < m_runs->rowCount(); ++row) {
        QStringList cells;
        for (const int column : {0, 1, 2, 3, 4, 6})
            cells << m_runs->item(row, column)->text().replace('|', "\\|");
        out += "| " + cells.join(" | ") + " |\n";
    }
    return out;
}

} // namespace ltlens::gui
