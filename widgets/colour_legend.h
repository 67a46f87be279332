#pragma once

#include <vector>

#include <QColor>
#include <QString>

class QPainter;
class QPalette;
class QRectF;

namespace ltlens::widgets {

class WklColourScale;

// One entry of a view's legend: a small symbol and what it means.
struct LegendEntry {
    enum class Symbol { Filled, Hollow, Ring, DashedRing, Outline, Line, DashedLine, ThickLine, Star };
    Symbol symbol = Symbol::Filled;
    QColor colour;
    QString text;
};

// The legend column both views draw at their right edge: a vertical wKL colour bar with
// labelled decades, then the symbol entries. Only paints; every string comes from the caller or
// the scale's cached ticks, so a frame allocates nothing.
class LegendPainter {
public:
    static constexpr double kWidth = 170.0; // pixels reserved at the right edge of a view

    // Draws into `column` (the reserved strip); returns the height used.
    static double paint(QPainter& painter, const QRectF& column, const WklColourScale& scale,
                        const std::vector<LegendEntry>& entries, const QPalette& palette);
};

} // namespace ltlens::widgets
