#include "colour_legend.h"

#include "colormap.h"

#include <algorithm>

#include <QFontMetricsF>
#include <QImage>
#include <QPainter>
#include <QPalette>

namespace ltlens::widgets {

namespace {

// The bar as a 1x256 image, built once: drawing it scaled is cheaper than a gradient per frame.
const QImage& colourBarImage()
{
    static const QImage image = [] {
        QImage img(1, 256, QImage::Format_RGB32);
        for (int y = 0; y < 256; ++y)
            img.setPixel(0, y, viridis(1.0 - y / 255.0).rgb()); // top = smallest wKL = brightest
        return img;
    }();
    return image;
}

void paintSymbol(QPainter& p, const QRectF& box, const LegendEntry& entry, const QPalette& palette)
{
    const QColor canvas = canvasColour(palette);
    const QColor text = canvasTextColour(palette);
    const QRectF square = box.adjusted(1, 1, -1, -1);
    const QPointF left(box.left(), box.center().y());
    const QPointF right(box.right(), box.center().y());
    p.save();
    p.setBrush(Qt::NoBrush);
    switch (entry.symbol) {
    case LegendEntry::Symbol::Filled:
        p.fillRect(square, entry.colour);
        break;
    case LegendEntry::Symbol::Hollow: {
        p.fillRect(square, entry.colour);
        const double inset = square.width() * 0.28;
        p.fillRect(square.adjusted(inset, inset, -inset, -inset), canvas);
        break;
    }
    case LegendEntry::Symbol::Ring:
        p.setRenderHint(QPainter::Antialiasing);
        p.setPen(QPen(entry.colour, 2.0));
        p.drawEllipse(box.adjusted(1, 1, -1, -1));
        break;
    case LegendEntry::Symbol::DashedRing:
        p.setRenderHint(QPainter::Antialiasing);
        p.setPen(QPen(entry.colour, 1.4, Qt::DashLine));
        p.drawEllipse(box.adjusted(1, 1, -1, -1));
        break;
    case LegendEntry::Symbol::Outline:
        p.fillRect(square, notEvaluatedColour(palette));
        p.setPen(QPen(entry.colour, 2.5));
        p.drawRect(square);
        break;
    case LegendEntry::Symbol::Line:
    case LegendEntry::Symbol::DashedLine:
    case LegendEntry::Symbol::ThickLine: {
        p.setRenderHint(QPainter::Antialiasing);
        QPen pen(entry.colour, entry.symbol == LegendEntry::Symbol::ThickLine ? 3.5 : 1.5);
        if (entry.symbol == LegendEntry::Symbol::DashedLine)
            pen.setStyle(Qt::DashLine);
        p.setPen(pen);
        p.drawLine(left, right);
        break;
    }
    case LegendEntry::Symbol::Star:
        p.setPen(entry.colour.isValid() ? entry.colour : text);
        p.drawText(box, Qt::AlignCenter, QStringLiteral("★"));
        break;
    }
    p.restore();
}

} // namespace

double LegendPainter::paint(QPainter& p, const QRectF& column, const WklColourScale& scale,
                            const std::vector<LegendEntry>& entries, const QPalette& palette)
{
    const QColor canvas = canvasColour(palette);
    const QColor text = canvasTextColour(palette);
    p.save();
    p.setClipRect(column);
    p.fillRect(column, mixColours(canvas, text, 0.04));
    p.setPen(mixColours(canvas, text, 0.25));
    p.drawLine(column.topLeft(), column.bottomLeft());

    const QFontMetricsF metrics(p.font());
    const double line = metrics.height();
    const double x = column.left() + 12.0;
    double y = column.top() + 10.0;
    p.setPen(text);
    p.drawText(QRectF(x, y, column.width() - 20.0, line), Qt::AlignLeft | Qt::AlignVCenter,
               scale.scoreName() + QStringLiteral(" (log scale)"));
    y += line + 8.0;

    // The bar shrinks on short views so the entries below still fit.
    const double entriesHeight = static_cast<double>(entries.size()) * (line + 6.0) + 16.0;
    const double barHeight = std::clamp(column.bottom() - y - entriesHeight - line, 60.0, 240.0);
    const QRectF bar(x, y + line * 0.5, 16.0, barHeight);
    p.drawImage(bar, colourBarImage());
    p.setPen(mixColours(canvas, text, 0.5));
    p.drawRect(bar);
    p.setPen(text);
    const double lo = scale.minLog();
    const double hi = scale.maxLog();
    for (const auto& tick : scale.ticks()) {
        const double ty = bar.top() + (tick.logWkl - lo) / (hi - lo) * bar.height();
        p.drawLine(QPointF(bar.right(), ty), QPointF(bar.right() + 5.0, ty));
        p.drawText(
            QRectF(bar.right() + 8.0, ty - line * 0.5, column.right() - bar.right() - 10.0, line),
            Qt::AlignLeft | Qt::AlignVCenter, tick.label);
    }
    y = bar.bottom() + line * 0.5 + 16.0;

    for (const auto& entry : entries) {
        const QRectF symbol(x, y + (line - 14.0) * 0.5, 14.0, 14.0);
        paintSymbol(p, symbol, entry, palette);
        p.setPen(text);
        p.drawText(QRectF(x + 22.0, y, column.right() - x - 26.0, line),
                   Qt::AlignLeft | Qt::AlignVCenter,
                   metrics.elidedText(entry.text, Qt::ElideRight, column.right() - x - 26.0));
        y += line + 6.0;
    }
    p.restore();
    return y - column.top();
}

} // namespace ltlens::widgets
