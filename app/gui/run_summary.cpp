#include "run_summary.h"

#include "colormap.h"
#include "experiment/experiment.h"
#include "logic/printers.h"
#include "search/gap_problem.h"
#include "store/run_result.h"

#include <algorithm>

#include <QTextCursor>

namespace ltlens::gui {

namespace {

// The landscape's figures as the CLI's `landscape` prints them, with the ten most frequent ends.
QString landscapeMarkdown(const search::Landscape& l)
{
    QString md = QObject::tr("\n\n**Landscape.** One uniformly drawn start finds the optimum "
                             "with probability %1 (%2 bit-vector starts) or %3 (%4 class starts); "
                             "a start evaluates %5 candidates on average.\n\n")
                     .arg(l.successVectors, 0, 'f', 3)
                     .arg(l.vectorStarts)
                     .arg(l.successClasses, 0, 'f', 3)
                     .arg(l.classStarts)
                     .arg(l.meanEvaluated, 0, 'f', 1);
    md += QObject::tr("| Share of starts | wKL | Where single starts end |\n|---:|---:|:---|\n");
    int shown = 0;
    for (const auto& optimum : l.optima) {
        if (++shown > 10)
            break;
        md += QStringLiteral("| %1 | %2 | `%3` |\n")
                  .arg(static_cast<double>(optimum.vectorStarts) / std::max(l.vectorStarts, 1), 0,
                       'f', 3)
                  .arg(optimum.wkl, 0, 'e', 3)
                  .arg(QString::fromStdString(optimum.spec));
    }
    return md;
}

// The answer, and a warning when the gap's temperature fit ran to a bound.
QString answerHtml(const store::RunResult& run)
{
    if (!run.answer.best)
        return {};
    const auto& b = *run.answer.best;
    const bool found = run.targetSpec && logic::canonicalKey(*run.targetSpec) == b.key;
    QString html =
        QObject::tr("<p>Best: <b>%1</b> (%2 %3)%4</p>")
            .arg(QString::fromStdString(logic::toUnicode(b.canonical, run.predicateNames))
                     .toHtmlEscaped())
            .arg(widgets::scoreName(b))
            .arg(b.rankedScore(), 0, 'e', 3)
            .arg(run.targetSpec ? (found ? QObject::tr(" — the target's explanation")
                                         : QObject::tr(" — not the target's"))
                                : QString());
    if (b.rankedByGap && (b.gapTemperature >= search::kMaxGapTemperature * (1.0 - 1e-9) ||
                          b.gapTemperature <= search::kMinGapTemperature * (1.0 + 1e-9)))
        html += QObject::tr("<p style='color:#d93025'>The fitted temperature is at its bound "
                            "(%1): the target's actions do not follow its own Q-values under the "
                            "answer, so the gap cannot rank it. Compare with the wKL score.</p>")
                    .arg(b.gapTemperature);
    return html;
}

} // namespace

RunSummaryView::RunSummaryView(QWidget* parent)
    : QTextBrowser(parent)
{
    setObjectName("summary");
    setMinimumHeight(80);
}

void RunSummaryView::showExperiment(const Experiment& ex, int classes, std::int64_t strings,
                                    const std::string& targetDescription)
{
    setHtml(tr("<p><b>%1</b>: %2 predicates, %3 canonical candidates (%4 reference strings).<br>"
               "Target: %5</p><p>Start a search with <b>Run &gt; Start search</b> (Ctrl+R).</p>")
                .arg(QString::fromStdString(ex.name))
                .arg(ex.predicates.size())
                .arg(classes)
                .arg(strings)
                .arg(QString::fromStdString(targetDescription).toHtmlEscaped()));
}

void RunSummaryView::showRun(const store::RunResult& run, bool withAnswer)
{
    if (!withAnswer) {
        setMarkdown(QString::fromStdString(store::tableMarkdown(run)));
        return;
    }
    setHtml(answerHtml(run));
    QTextCursor cursor(document());
    cursor.movePosition(QTextCursor::End);
    cursor.insertMarkdown(QString::fromStdString(store::tableMarkdown(run, 10)));
    if (run.landscape)
        cursor.insertMarkdown(landscapeMarkdown(*run.landscape));
}

} // namespace ltlens::gui
