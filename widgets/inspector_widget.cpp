#include "inspector_widget.h"

#include "colormap.h"
#include "fspa_view.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "logic/space.h"
#include "search/replicate_statistics.h"
#include "util/proportion.h"

#include <cmath>

#include <QAbstractItemView>
#include <QApplication>
#include <QClipboard>
#include <QCompleter>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QStringListModel>
#include <QVBoxLayout>

namespace ltlens::widgets {

FormulaEdit::FormulaEdit(QWidget* parent)
    : QLineEdit(parent)
    , m_completer(new QCompleter(this))
{
    m_completer->setWidget(this);
    m_completer->setCaseSensitivity(Qt::CaseInsensitive);
    m_completer->setCompletionMode(QCompleter::PopupCompletion);
    connect(this, &QLineEdit::textEdited, this, &FormulaEdit::updateCompletion);
    connect(m_completer, qOverload<const QString&>(&QCompleter::activated), this,
            &FormulaEdit::insertCompletion);
}

void FormulaEdit::setWords(const QStringList& words)
{
    m_completer->setModel(new QStringListModel(words, m_completer));
}

namespace {
bool isWordChar(QChar c)
{
    return c.isLetterOrNumber() || c == '_';
}
} // namespace

void FormulaEdit::updateCompletion()
{
    const QString t = text();
    int start = cursorPosition();
    while (start > 0 && isWordChar(t[start - 1]))
        --start;
    const QString prefix = t.mid(start, cursorPosition() - start);
    if (prefix.size() < 1 || prefix == "F" || prefix == "G") {
        m_completer->popup()->hide();
        return;
    }
    m_completer->setCompletionPrefix(prefix);
    if (m_completer->completionCount() == 0) {
        m_completer->popup()->hide();
        return;
    }
    m_completer->popup()->setCurrentIndex(m_completer->completionModel()->index(0, 0));
    m_completer->complete();
}

void FormulaEdit::insertCompletion(const QString& word)
{
    QString t = text();
    int start = cursorPosition();
    while (start > 0 && isWordChar(t[start - 1]))
        --start;
    int end = cursorPosition();
    while (end < t.size() && isWordChar(t[end]))
        ++end;
    t.replace(start, end - start, word);
    setText(t);
    setCursorPosition(start + static_cast<int>(word.size()));
}

InspectorWidget::InspectorWidget(QWidget* parent)
    : QWidget(parent)
    , m_edit(new FormulaEdit(this))
    , m_error(new QLabel(this))
    , m_unicode(new QLabel(this))
    , m_english(new QLabel(this))
    , m_numbers(new QLabel(this))
    , m_fspa(new FspaView(this))
    , m_neighbours(new QListWidget(this))
    , m_evaluate(new QPushButton(tr("Evaluate"), this))
{
    auto* layout = new QVBoxLayout(this);
    auto* row = new QHBoxLayout;
    m_edit->setPlaceholderText(tr("Type a formula, e.g. F(psi_a & !psi_b) & G(!psi_c | psi_d)"));
    m_edit->setClearButtonEnabled(true);
    row->addWidget(m_edit, 1);
    row->addWidget(m_evaluate);
    auto* copyLatex = new QPushButton(tr("Copy LaTeX"), this);
    auto* copyAscii = new QPushButton(tr("Copy ASCII"), this);
    row->addWidget(copyLatex);
    row->addWidget(copyAscii);
    layout->addLayout(row);
    m_error->setWordWrap(true);
    m_error->setTextFormat(Qt::RichText);
    m_error->hide();
    layout->addWidget(m_error);
    QFont big = m_unicode->font();
    big.setPointSizeF(big.pointSizeF() * 1.35);
    m_unicode->setFont(big);
    m_unicode->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_unicode->setWordWrap(true);
    m_english->setWordWrap(true);
    m_english->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_numbers->setTextFormat(Qt::RichText);
    // The long rows (fidelity, replicates) wrap inside the dock rather than widening the table
    // past it, which pushed the right-hand column out of view.
    m_numbers->setWordWrap(true);
    m_numbers->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_unicode);
    layout->addWidget(m_english);
    layout->addWidget(m_numbers);
    layout->addWidget(m_fspa);
    layout->addWidget(new QLabel(tr("Neighbours (click to inspect):"), this));
    layout->addWidget(m_neighbours, 1);

    auto go = [this] {
        if (auto e = parseInput()) {
            showCandidate(*e, 0);
            emit evaluateRequested(*e);
        }
    };
    connect(m_evaluate, &QPushButton::clicked, this, go);
    connect(m_edit, &QLineEdit::returnPressed, this, go);
    connect(m_edit, &QLineEdit::textEdited, this, [this] { m_error->hide(); });
    connect(copyLatex, &QPushButton::clicked, this, [this] {
        if (m_current)
            QApplication::clipboard()->setText(
                QString::fromStdString(logic::toLatex(*m_current, m_predicates.names())));
    });
    connect(copyAscii, &QPushButton::clicked, this, [this] {
        if (m_current)
            QApplication::clipboard()->setText(
                QString::fromStdString(logic::canonicalString(*m_current, m_predicates.names())));
    });
    connect(m_neighbours, &QListWidget::itemActivated, this, [this](QListWidgetItem* item) {
        const int k = item->data(Qt::UserRole).toInt();
        if (k >= 0 && k < static_cast<int>(m_neighbourList.size()))
            emit candidateActivated(m_neighbourList[static_cast<size_t>(k)]);
    });
    connect(m_neighbours, &QListWidget::itemClicked, m_neighbours, &QListWidget::itemActivated);
}

void InspectorWidget::setContext(const logic::PredicateSet& predicates,
                                 const logic::SpaceOptions& options, EvaluationLookup lookup)
{
    m_predicates = predicates;
    m_options = options;
    m_lookup = std::move(lookup);
    QStringList words;
    for (const auto& n : predicates.names())
        words << QString::fromStdString(n);
    words << "and"
          << "or"
          << "not";
    m_edit->setWords(words);
    m_current.reset();
    m_unicode->clear();
    m_english->clear();
    m_numbers->clear();
    m_fspa->clear();
    m_neighbours->clear();
}

std::optional<logic::Explanation> InspectorWidget::parseInput()
{
    try {
        auto e = logic::parseExplanation(m_edit->text().toStdString(), m_predicates);
        if (!e.isValid()) {
            showError(tr("each part needs at least one predicate"), 0);
            return std::nullopt;
        }
        m_error->hide();
        return e;
    } catch (const logic::ParseError& err) {
        showError(QString::fromStdString(err.detail()), err.column());
        return std::nullopt;
    }
}

void InspectorWidget::showError(const QString& text, int column)
{
    QString shown = text.toHtmlEscaped();
    if (column > 0) {
        const QString t = m_edit->text();
        const int k = column - 1;
        const QString before = t.left(k).toHtmlEscaped();
        const QString at = k < t.size() ? t.mid(k, 1).toHtmlEscaped() : QStringLiteral("&nbsp;");
        const QString after = t.mid(k + 1).toHtmlEscaped();
        shown = tr("column %1: %2<br><code>%3<span "
                   "style='background:#f28b82;color:black'>%4</span>%5</code>")
                    .arg(column)
                    .arg(text.toHtmlEscaped(), before, at, after);
    }
    m_error->setText("<span style='color:#d93025'>" + shown + "</span>");
    m_error->show();
}

QString InspectorWidget::numbersText() const
{
    return m_numbers->text();
}

QString InspectorWidget::errorText() const
{
    return m_error->isHidden() ? QString() : m_error->text();
}

void InspectorWidget::showCandidate(const logic::Explanation& e, int rank)
{
    m_current = logic::canonicalize(e);
    const auto names = m_predicates.names();
    m_edit->setText(QString::fromStdString(logic::canonicalString(e, names)));
    m_edit->setCursorPosition(0); // a long formula shows its start, not its end
    m_unicode->setText(QString::fromStdString(logic::toUnicode(*m_current, names)));
    m_english->setText(QString::fromStdString(logic::toEnglish(*m_current, m_predicates)));
    m_fspa->setAutomaton(*m_current, names);
    m_neighbourList = logic::neighbourhood(e, m_options);
    refresh(rank);
}

namespace {

// Several RL trainings of one formula: their wKLs side by side (the kept one in bold), since
// training noise can be as large as the gap between neighbouring formulas.
QString replicatesRow(const search::CandidateEvaluation& e)
{
    if (e.replicateWkl.empty())
        return {};
    QStringList values;
    for (size_t k = 0; k < e.replicateWkl.size(); ++k) {
        const QString v = QString::number(e.replicateWkl[k], 'e', 3);
        // The gap's replicates are estimates averaged, not trainings of which one is kept.
        const bool kept = !e.rankedByGap && static_cast<int>(k) == e.keptReplicate;
        values << (kept ? "<b>" + v + "</b>" : v);
    }
    const auto summary = search::replicateSummary(e);
    const QString spread = summary.hasSpread()
                               ? InspectorWidget::tr("; mean %1 ± %2 (standard error)")
                                     .arg(QString::number(summary.mean, 'e', 3),
                                          QString::number(summary.standardError, 'e', 1))
                               : QString();
    return InspectorWidget::tr("<tr><td>replicates</td><td colspan=3>%1 %2%3</td></tr>")
        .arg(e.rankedByGap ? InspectorWidget::tr("gap") : InspectorWidget::tr("wKL"),
             values.join(", "), spread);
}

// Under the optimality gap: the improvement step's temperature, and the paper's wKL where it was
// computed too (the states breakdown computes it).
QString gapRow(const search::CandidateEvaluation& e)
{
    if (!e.rankedByGap)
        return {};
    return InspectorWidget::tr("<tr><td>temperature</td><td>%1</td><td>&nbsp;&nbsp;paper's "
                               "wKL</td><td>%2</td></tr>")
        .arg(QString::number(e.gapTemperature, 'g', 4),
             std::isnan(e.wkl) ? InspectorWidget::tr("not computed") : formatWkl(e.wkl, 3));
}

// How often episodes satisfy the formula with the target acting and with a random policy
// acting, where they were computed; Monte Carlo figures with their 95% Wilson intervals.
QString fidelityRow(const search::CandidateEvaluation& e)
{
    if (std::isnan(e.targetSatisfaction))
        return {};
    const int n = e.fidelityEpisodes;
    const auto figure = [n](double p) {
        const QString value = QString::number(100.0 * p, 'f', 1) + QStringLiteral("%");
        if (n <= 0)
            return value;
        const auto [lo, hi] = wilsonInterval(p, n);
        return value +
               QStringLiteral(" [%1, %2]")
                   .arg(QString::number(100.0 * lo, 'f', 1), QString::number(100.0 * hi, 'f', 1));
    };
    const QString episodes =
        n > 0 ? InspectorWidget::tr(" (%1 episodes each, 95% intervals)").arg(n) : QString();
    // A gap candidate estimated on a simulator has no policy of its own: its P(goal) is the
    // target's, on the formula's product.
    if (e.learner == "none")
        return InspectorWidget::tr("<tr><td>satisfied by</td><td colspan=3>the target %1, a "
                                   "random policy %2%3</td></tr>")
            .arg(figure(e.targetSatisfaction), figure(e.uniformSatisfaction), episodes);
    return InspectorWidget::tr("<tr><td>satisfied by</td><td colspan=3>the target %1, this "
                               "policy %2, a random policy %3%4</td></tr>")
        .arg(figure(e.targetSatisfaction), figure(e.goalProbability), figure(e.uniformSatisfaction),
             episodes);
}

} // namespace

void InspectorWidget::refresh(int rank)
{
    if (!m_current)
        return;
    const auto names = m_predicates.names();
    const auto eval = m_lookup ? m_lookup(logic::canonicalKey(*m_current)) : std::nullopt;
    if (eval) {
        const QString scoreRow =
            tr("<table cellspacing=4>"
               "<tr><td>%1</td><td><b>%2</b></td><td>&nbsp;&nbsp;utility</td><td>%3</td></tr>")
                .arg(scoreName(*eval), formatWkl(eval->rankedScore(), 3),
                     QString::number(eval->utility, 'e', 3)) +
            gapRow(*eval);
        m_numbers->setText(
            scoreRow +
            tr("<tr><td>return</td><td>%3</td><td>&nbsp;&nbsp;filter</td><td>%4</td></tr>"
               "<tr><td>P(goal)</td><td>%5</td><td>&nbsp;&nbsp;P(trap)</td><td>%6</td></tr>"
               "<tr><td>entropy</td><td>%7</td><td>&nbsp;&nbsp;rank</td><td>%8</td></tr>"
               "<tr><td>learner</td><td>%9</td><td>&nbsp;&nbsp;time</td><td>%10 ms, %11 "
               "sweeps</td></tr>"
               "<tr><td>states</td><td>%12</td><td></td><td></td></tr>%13%14</table>")
                .arg(formatMeasured(eval->expectedReturn, 'f', 4),
                     eval->passedFilter ? tr("passed")
                                        : tr("<span style='color:#d93025'>filtered out</span>"),
                     formatMeasured(eval->goalProbability, 'f', 4),
                     formatMeasured(eval->trapProbability, 'f', 4),
                     QString::number(eval->entropy, 'f', 3),
                     rank > 0 ? QString::number(rank) : tr("–"),
                     QString::fromStdString(eval->learner))
                .arg(QString::number(eval->seconds * 1e3, 'f', 1))
                .arg(eval->sweeps)
                .arg(eval->evaluatedStates)
                .arg(fidelityRow(*eval))
                .arg(replicatesRow(*eval)));
        m_evaluate->setEnabled(false);
    } else {
        m_numbers->setText(tr("<i>not evaluated yet</i>"));
        m_evaluate->setEnabled(true);
    }
    m_neighbours->clear();
    for (size_t k = 0; k < m_neighbourList.size(); ++k) {
        const auto& n = m_neighbourList[k];
        const auto ne = m_lookup ? m_lookup(logic::canonicalKey(n)) : std::nullopt;
        const QString value =
            ne ? formatWkl(ne->rankedScore()) + (ne->passedFilter ? "" : tr(" (filtered)"))
               : tr("not evaluated");
        auto* item = new QListWidgetItem(
            QString::fromStdString(logic::toUnicode(logic::canonicalize(n), names)) + "    " +
                value,
            m_neighbours);
        item->setData(Qt::UserRole, static_cast<int>(k));
    }
}

} // namespace ltlens::widgets
