#include "label_wrap.h"

#include <algorithm>

#include <QFontMetricsF>
#include <QStringList>

namespace ltlens::widgets {

namespace {

// Words glued to the operator before them, so that a line never ends in ∧ or ∨.
QStringList unitsOf(const QString& part)
{
    QStringList units;
    const QStringList words = part.split(QLatin1Char(' '), Qt::SkipEmptyParts);
    QString pending;
    for (const QString& word : words) {
        if (word == QStringLiteral("∧") || word == QStringLiteral("∨")) {
            pending = word;
            continue;
        }
        units.push_back(pending.isEmpty() ? word : pending + QLatin1Char(' ') + word);
        pending.clear();
    }
    if (!pending.isEmpty())
        units.push_back(pending);
    return units;
}

std::vector<QString> wrapGreedy(const std::vector<QStringList>& parts, const QFontMetricsF& metrics,
                                double width)
{
    std::vector<QString> lines;
    for (const QStringList& units : parts) {
        QString line;
        for (const QString& unit : units) {
            const QString candidate = line.isEmpty() ? unit : line + QLatin1Char(' ') + unit;
            if (!line.isEmpty() && metrics.horizontalAdvance(candidate) > width) {
                lines.push_back(line);
                line = unit;
            } else {
                line = candidate;
            }
        }
        if (!line.isEmpty())
            lines.push_back(line);
    }
    return lines;
}

} // namespace

std::vector<QString> wrapForSquare(const QString& formula, const QFontMetricsF& metrics)
{
    std::vector<QStringList> parts;
    const qsizetype at = formula.indexOf(QStringLiteral(") ∧ □("));
    if (at < 0) {
        parts.push_back(unitsOf(formula));
    } else {
        parts.push_back(unitsOf(formula.left(at + 1)));
        parts.push_back(unitsOf(formula.mid(at + 2)));
    }
    double widest = 0.0;
    for (const auto& units : parts)
        for (const auto& unit : units)
            widest = std::max(widest, metrics.horizontalAdvance(unit));
    const double total = std::max(widest, metrics.horizontalAdvance(formula));
    std::vector<QString> best;
    double bestScale = 0.0;
    // A dozen widths between the widest unit and the whole formula cover every distinct wrap of
    // these short formulas.
    for (int step = 0; step <= 12; ++step) {
        const double width = widest + (total - widest) * step / 12.0;
        std::vector<QString> lines = wrapGreedy(parts, metrics, width);
        double used = 0.0;
        for (const auto& line : lines)
            used = std::max(used, metrics.horizontalAdvance(line));
        const double scale =
            std::min(1.0 / used, 1.0 / (static_cast<double>(lines.size()) * metrics.height()));
        if (scale > bestScale * (1.0 + 1e-9)) {
            bestScale = scale;
            best = std::move(lines);
        }
    }
    return best;
}

} // namespace ltlens::widgets
