#include "lattice_view.h"

#include "label_wrap.h"
#include "logic/printers.h"

#include <algorithm>
#include <cmath>

#include <QEvent>
#include <QFontMetricsF>
#include <QHelpEvent>
#include <QPainter>
#include <QToolTip>

namespace ltlens::widgets {

namespace {

constexpr double kLabelFontPixels = 11.0; // node labels are laid out at this size, then scaled
constexpr double kBlockFontPixels = 12.0; // block labels likewise
constexpr double kMaxBlockFontPixels = 15.0;
constexpr double kMinLabelPixels = 7.0;    // smaller text is noise, not information
constexpr double kLabelMinNodePixels = 44; // node size from which labels are tried at all
constexpr double kHollowMinPixels = 4.0;   // below this a hole would vanish; fade instead

} // namespace

LatticeView::LatticeView(QWidget* parent)
    : CanvasView(parent)
{
    setAttribute(Qt::WA_Hover, false); // hover handling is ours (mouse tracking), no style repaints
    rebuildLegend();
}

LatticeView::~LatticeView() = default;

void LatticeView::setSpace(std::shared_ptr<const logic::ExplanationSpace> space)
{
    m_space = std::move(space);
    m_layout = m_space ? layoutLattice(*m_space) : LatticeLayout{};
    m_labelNames.clear();
    if (m_space)
        for (const auto& name : m_space->names())
            m_labelNames.push_back(name.rfind("psi_", 0) == 0 && name.size() > 4 ? name.substr(4)
                                                                                 : name);
    const size_t n = m_space ? static_cast<size_t>(m_space->classCount()) : 0;
    m_nodes.assign(n, Node{});
    m_text.clear();
    m_text.resize(n);
    m_neighbours.assign(n, {});
    m_neighboursKnown.assign(n, false);
    rebuildBlockLabels();
    m_paths.clear();
    m_target.reset();
    m_plausible.clear();
    m_selected.reset();
    m_hovered.reset();
    m_evaluatedCount = 0;
    m_scale.reset();
    m_colourRevision = -1;
    m_statusDirty = true;
    rebuildLegend();
    contentBoundsChanged();
    resetView();
}

void LatticeView::rebuildBlockLabels()
{
    m_blockLabels.clear();
    const QFontMetricsF metrics(pixelFont(font(), kBlockFontPixels));
    m_blockLineHeight = metrics.height();
    auto prepared = [](const QString& text) {
        QStaticText s(text);
        s.setTextFormat(Qt::PlainText);
        s.setPerformanceHint(QStaticText::AggressiveCaching);
        return s;
    };
    for (const auto& block : m_layout.blocks) {
        BlockLabel label;
        label.oneLine = prepared(block.label);
        label.oneLineWidth = metrics.horizontalAdvance(block.label);
        // Break after the separator closest to the middle.
        const qsizetype middle = block.label.size() / 2;
        qsizetype breakAt = -1;
        for (qsizetype at = block.label.indexOf(QLatin1Char(' ')); at >= 0;
             at = block.label.indexOf(QLatin1Char(' '), at + 1))
            if (at > 3 && (breakAt < 0 || std::abs(at - middle) < std::abs(breakAt - middle)))
                breakAt = at;
        if (breakAt > 0) {
            const QString first = block.label.left(breakAt);
            const QString second = QStringLiteral("   ") + block.label.mid(breakAt + 1).trimmed();
            label.twoLines = {prepared(first), prepared(second)};
            label.twoLinesWidth =
                std::max(metrics.horizontalAdvance(first), metrics.horizontalAdvance(second));
        }
        m_blockLabels.push_back(std::move(label));
    }
}

int LatticeView::indexOf(const logic::CanonicalKey& key) const
{
    if (!m_space)
        return -1;
    const auto index = m_space->classIndex(key);
    return index ? *index : -1;
}

void LatticeView::setEvaluation(const search::CandidateEvaluation& evaluation)
{
    const int index = indexOf(evaluation.key);
    if (index < 0)
        return;
    Node& node = m_nodes[static_cast<size_t>(index)];
    if (!node.evaluated) {
        ++m_evaluatedCount;
        m_statusDirty = true;
    }
    node.evaluated = true;
    node.passedFilter = evaluation.passedFilter;
    node.wkl = evaluation.rankedScore();
    node.expectedReturn = evaluation.expectedReturn;
    m_scale.setScoreName(scoreName(evaluation));
    // A widened automatic range recolours every node at the next paint; otherwise only this one.
    if (!m_scale.include(node.wkl) && m_colourRevision == m_scale.revision())
        node.colour = m_scale.colour(node.wkl);
    update();
}

void LatticeView::clearEvaluations()
{
    for (auto& node : m_nodes)
        node = Node{};
    m_evaluatedCount = 0;
    m_scale.reset();
    m_colourRevision = -1;
    m_statusDirty = true;
    update();
}

void LatticeView::setSearchPath(int start, const std::vector<logic::CanonicalKey>& path)
{
    std::vector<int> nodes;
    nodes.reserve(path.size());
    for (const auto& key : path)
        if (const int index = indexOf(key); index >= 0)
            nodes.push_back(index);
    m_paths[start] = std::move(nodes);
    rebuildLegend();
    update();
}

void LatticeView::clearSearchPaths()
{
    m_paths.clear();
    rebuildLegend();
    update();
}

void LatticeView::setTarget(std::optional<logic::CanonicalKey> target)
{
    m_target.reset();
    if (target)
        if (const int index = indexOf(*target); index >= 0)
            m_target = index;
    update();
}

void LatticeView::setPlausible(const std::vector<logic::CanonicalKey>& keys)
{
    std::vector<int> indices;
    for (const auto& key : keys)
        if (const int index = indexOf(key); index >= 0)
            indices.push_back(index);
    if (indices == m_plausible)
        return;
    m_plausible = std::move(indices);
    update();
}

void LatticeView::select(const logic::CanonicalKey& key)
{
    const int index = indexOf(key);
    if (index < 0)
        m_selected.reset();
    else
        m_selected = index;
    update();
}

void LatticeView::clearSelection()
{
    m_selected.reset();
    update();
}

std::optional<logic::CanonicalKey> LatticeView::selectedKey() const
{
    if (!m_selected || !m_space)
        return std::nullopt;
    return m_space->classes()[static_cast<size_t>(*m_selected)].key;
}

bool LatticeView::find(const QString& text)
{
    if (!m_space || text.isEmpty())
        return false;
    for (int i = 0; i < nodeCount(); ++i) {
        const NodeText& t = textOf(i);
        if (!t.reference.contains(text, Qt::CaseInsensitive) &&
            !t.unicode.contains(text, Qt::CaseInsensitive))
            continue;
        m_selected = i;
        ensureVisible(m_layout.nodeCentre(i));
        update();
        emit nodeSelected(m_space->classes()[static_cast<size_t>(i)].key);
        return true;
    }
    return false;
}

void LatticeView::setColourRange(double minLogWkl, double maxLogWkl)
{
    m_scale.setRange(minLogWkl, maxLogWkl);
    update();
}

void LatticeView::setAutomaticColourRange()
{
    m_scale.setAutomatic();
    for (const auto& node : m_nodes)
        if (node.evaluated)
            m_scale.include(node.wkl);
    update();
}

std::optional<QRectF> LatticeView::nodeSceneRect(const logic::CanonicalKey& key) const
{
    const int index = indexOf(key);
    if (index < 0)
        return std::nullopt;
    return m_layout.nodeRect(index);
}

std::optional<QRectF> LatticeView::nodeRect(const logic::CanonicalKey& key) const
{
    const auto scene = nodeSceneRect(key);
    if (!scene)
        return std::nullopt;
    return view().toWidget(*scene);
}

std::optional<QColor> LatticeView::nodeColour(const logic::CanonicalKey& key) const
{
    const int index = indexOf(key);
    if (index < 0)
        return std::nullopt;
    refreshColours();
    return m_nodes[static_cast<size_t>(index)].colour;
}

void LatticeView::refreshColours() const
{
    const QColor grey = notEvaluatedColour(palette());
    if (m_colourRevision == m_scale.revision() && grey == m_greyFor)
        return;
    for (auto& node : m_nodes)
        node.colour = node.evaluated ? m_scale.colour(node.wkl) : grey;
    m_colourRevision = m_scale.revision();
    m_greyFor = grey;
}

const LatticeView::NodeText& LatticeView::textOf(int node) const
{
    auto& slot = m_text[static_cast<size_t>(node)];
    if (!slot) {
        const auto& cls = m_space->classes()[static_cast<size_t>(node)];
        slot = std::make_unique<NodeText>();
        slot->unicode = QString::fromStdString(logic::toUnicode(cls.canonical, m_space->names()));
        slot->reference =
            QString::fromStdString(logic::toReference(cls.canonical, m_space->names()));
    }
    return *slot;
}

const LatticeView::NodeText& LatticeView::labelOf(int node) const
{
    textOf(node);
    NodeText& slot = *m_text[static_cast<size_t>(node)];
    if (slot.label.empty()) {
        // Labels are tiny: they drop the "ψ_" every name shares; the tooltip has the full text.
        const auto& cls = m_space->classes()[static_cast<size_t>(node)];
        const QFontMetricsF metrics(pixelFont(font(), kLabelFontPixels));
        const QString formula =
            QString::fromStdString(logic::toUnicode(cls.canonical, m_labelNames));
        slot.labelWidth = 0.0;
        for (const QString& line : wrapForSquare(formula, metrics)) {
            QStaticText text(line);
            text.setTextFormat(Qt::PlainText);
            text.setPerformanceHint(QStaticText::AggressiveCaching);
            slot.label.push_back(text);
            slot.labelWidth = std::max(slot.labelWidth, metrics.horizontalAdvance(line));
        }
        slot.labelHeight = metrics.height() * static_cast<double>(slot.label.size());
    }
    return slot;
}

const std::vector<int>& LatticeView::neighboursOf(int node) const
{
    const auto n = static_cast<size_t>(node);
    if (!m_neighboursKnown[n]) {
        const auto& cls = m_space->classes()[n];
        for (const auto& neighbour : logic::neighbourhood(cls.canonical, m_space->options()))
            if (const int index = indexOf(logic::canonicalKey(neighbour)); index >= 0)
                m_neighbours[n].push_back(index);
        m_neighboursKnown[n] = true;
    }
    return m_neighbours[n];
}

int LatticeView::nodeAtWidget(const QPointF& widgetPos) const
{
    if (!m_space || !QRectF(rect()).marginsRemoved(QMarginsF(overlayMargins())).contains(widgetPos))
        return -1;
    return m_layout.nodeAt(view().toScene(widgetPos));
}

QString LatticeView::tooltipFor(int node) const
{
    const NodeText& t = textOf(node);
    const Node& n = m_nodes[static_cast<size_t>(node)];
    QString tip = QStringLiteral("<b>%1</b><br><tt>%2</tt><br>")
                      .arg(t.unicode.toHtmlEscaped(), t.reference.toHtmlEscaped());
    if (!n.evaluated)
        return tip + tr("not evaluated");
    tip +=
        tr("%1 %2 · return %3<br>")
            .arg(m_scale.scoreName(), formatWkl(n.wkl), formatMeasured(n.expectedReturn, 'g', 4));
    return tip + (n.passedFilter ? tr("passed the return filter")
                                 : tr("<b>failed the return filter</b>"));
}

void LatticeView::rebuildLegend()
{
    const QPalette& pal = palette();
    m_legend = {
        {LegendEntry::Symbol::Filled, notEvaluatedColour(pal), tr("not evaluated")},
        {LegendEntry::Symbol::Hollow, viridis(0.5), tr("failed return filter")},
        {LegendEntry::Symbol::Outline, pal.color(QPalette::Highlight), tr("selected")},
        {LegendEntry::Symbol::Ring, canvasTextColour(pal), tr("target")},
        {LegendEntry::Symbol::DashedRing, canvasTextColour(pal), tr("plausible")},
        {LegendEntry::Symbol::Line, canvasTextColour(pal), tr("neighbours")},
    };
    constexpr int kMaxListedPaths = 6;
    int listed = 0;
    for (const auto& [start, path] : m_paths) {
        if (path.empty())
            continue;
        if (++listed > kMaxListedPaths) {
            m_legend.push_back(
                {LegendEntry::Symbol::Line, canvasTextColour(pal), tr("more starts…")});
            break;
        }
        m_legend.push_back({LegendEntry::Symbol::ThickLine, startColour(start),
                            tr("path of start %1").arg(start + 1)});
    }
}

QMargins LatticeView::overlayMargins() const
{
    const int status = static_cast<int>(QFontMetricsF(font()).height()) + 10;
    return {0, 0, static_cast<int>(LegendPainter::kWidth), status};
}

void LatticeView::paintContent(QPainter& painter, const QRect& area)
{
    const QColor canvas = canvasColour(palette());
    painter.fillRect(area, canvas);
    if (!m_space || m_nodes.empty()) {
        painter.setPen(canvasTextColour(palette()));
        painter.drawText(area, Qt::AlignCenter, tr("No explanation space"));
        return;
    }
    refreshColours();
    const QRectF visibleScene = view().toScene(QRectF(area));
    paintBlocks(painter, visibleScene);
    paintNodes(painter, visibleScene);
    paintNeighbourEdges(painter);
    paintSearchPaths(painter);
    paintMarkers(painter);
    paintLabels(painter, visibleScene);
    const QRectF legend(area.right() + 1 - LegendPainter::kWidth, area.top(), LegendPainter::kWidth,
                        area.height());
    LegendPainter::paint(painter, legend, m_scale, m_legend, palette());
    paintStatus(painter, area);
}

void LatticeView::paintBlocks(QPainter& painter, const QRectF& visibleScene) const
{
    const ZoomPan& v = view();
    const double cell = v.scale();
    const QColor text = canvasTextColour(palette());
    const QColor tint = mixColours(canvasColour(palette()), text, 0.05);

    // One font size for every block label (the largest that fits them all), each on one line
    // when that fits at that size and on two otherwise.
    const double room = LatticeLayout::kLabelHeight * cell;
    auto oneLineSize = [&](size_t b) {
        const double available = (m_layout.blocks[b].labelArea.width() + 1.0) * cell;
        return std::min({kMaxBlockFontPixels, room * 0.6,
                         available / m_blockLabels[b].oneLineWidth * kBlockFontPixels});
    };
    auto twoLineSize = [&](size_t b) {
        if (m_blockLabels[b].twoLinesWidth <= 0.0)
            return 0.0;
        const double available = (m_layout.blocks[b].labelArea.width() + 1.0) * cell;
        return std::min({kMaxBlockFontPixels, room * 0.4,
                         available / m_blockLabels[b].twoLinesWidth * kBlockFontPixels});
    };
    double pixels = kMaxBlockFontPixels;
    for (size_t b = 0; b < m_layout.blocks.size(); ++b)
        pixels = std::min(pixels, std::max(oneLineSize(b), twoLineSize(b)));
    const bool labels = pixels >= kMinLabelPixels;
    const double factor = pixels / kBlockFontPixels;

    painter.save();
    painter.setPen(text);
    painter.setFont(pixelFont(font(), kBlockFontPixels));
    for (size_t b = 0; b < m_layout.blocks.size(); ++b) {
        const auto& block = m_layout.blocks[b];
        if (!visibleScene.intersects(block.labelArea | block.cells))
            continue;
        // A faint backdrop makes each block read as one group when the nodes are tiny.
        const double pad = 0.35;
        painter.fillRect(v.toWidget(block.cells.adjusted(-pad, -pad, pad, pad)), tint);
        if (!labels)
            continue;
        const BlockLabel& label = m_blockLabels[b];
        const bool wrap = oneLineSize(b) < pixels - 1e-9;
        const QRectF area = v.toWidget(block.labelArea);
        const double textHeight = m_blockLineHeight * factor * (wrap ? 2.0 : 1.0);
        painter.save();
        painter.translate(area.left(), area.bottom() - textHeight - 0.12 * cell);
        painter.scale(factor, factor);
        if (wrap) {
            painter.drawStaticText(QPointF(0, 0), label.twoLines[0]);
            painter.drawStaticText(QPointF(0, m_blockLineHeight), label.twoLines[1]);
        } else {
            painter.drawStaticText(QPointF(0, 0), label.oneLine);
        }
        painter.restore();
    }
    painter.restore();
}

void LatticeView::paintNodes(QPainter& painter, const QRectF& visibleScene) const
{
    const ZoomPan& v = view();
    const double size = LatticeLayout::kNodeSize * v.scale();
    const double inset = (1.0 - LatticeLayout::kNodeSize) / 2.0;
    const QColor canvas = canvasColour(palette());
    const double hole = size * 0.28;
    for (const auto& block : m_layout.blocks) {
        if (!visibleScene.intersects(block.cells))
            continue;
        const QRectF part = visibleScene & block.cells;
        const int c0 = std::max(0, static_cast<int>(std::floor(part.left() - block.cells.left())));
        const int c1 = std::min(block.columns - 1,
                                static_cast<int>(std::floor(part.right() - block.cells.left())));
        const int r0 = std::max(0, static_cast<int>(std::floor(part.top() - block.cells.top())));
        const int r1 = std::min(block.rows - 1,
                                static_cast<int>(std::floor(part.bottom() - block.cells.top())));
        for (int r = r0; r <= r1; ++r) {
            for (int c = c0; c <= c1; ++c) {
                const int index = block.cellNode[static_cast<size_t>(r * block.columns + c)];
                if (index < 0)
                    continue;
                const Node& node = m_nodes[static_cast<size_t>(index)];
                const QPointF topLeft =
                    v.toWidget(block.cells.topLeft() + QPointF(c + inset, r + inset));
                const QRectF square(topLeft, QSizeF(size, size));
                if (!node.evaluated || node.passedFilter) {
                    painter.fillRect(square, node.colour);
                } else if (size >= kHollowMinPixels) {
                    painter.fillRect(square, node.colour);
                    painter.fillRect(square.adjusted(hole, hole, -hole, -hole), canvas);
                } else {
                    painter.fillRect(square, mixColours(node.colour, canvas, 0.65));
                }
            }
        }
    }
}

void LatticeView::paintNeighbourEdges(QPainter& painter) const
{
    const std::optional<int> focus = m_hovered ? m_hovered : m_selected;
    if (!focus)
        return;
    const ZoomPan& v = view();
    const QPointF from = v.toWidget(m_layout.nodeCentre(*focus));
    m_lineBuffer.clear();
    for (int neighbour : neighboursOf(*focus))
        m_lineBuffer.emplace_back(from, v.toWidget(m_layout.nodeCentre(neighbour)));
    QColor colour = canvasTextColour(palette());
    colour.setAlphaF(0.55f);
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setPen(QPen(colour, 1.3));
    painter.drawLines(m_lineBuffer.data(), static_cast<int>(m_lineBuffer.size()));
    colour.setAlphaF(0.9f);
    painter.setPen(QPen(colour, 1.0));
    painter.setBrush(Qt::NoBrush);
    for (int neighbour : neighboursOf(*focus))
        painter.drawRect(v.toWidget(m_layout.nodeRect(neighbour)).adjusted(-1, -1, 1, 1));
    painter.restore();
}

void LatticeView::paintSearchPaths(QPainter& painter) const
{
    if (m_paths.empty())
        return;
    const ZoomPan& v = view();
    const QColor canvas = canvasColour(palette());
    const double dot = std::clamp(v.scale() * 0.16, 2.5, 6.0);
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing);
    for (const auto& [start, path] : m_paths) {
        if (path.empty())
            continue;
        m_pointBuffer.clear();
        for (int node : path)
            m_pointBuffer.push_back(v.toWidget(m_layout.nodeCentre(node)));
        const int count = static_cast<int>(m_pointBuffer.size());
        const QColor colour = startColour(start);
        // A halo in the background colour keeps the line visible over any node colour.
        painter.setBrush(Qt::NoBrush);
        painter.setPen(QPen(canvas, 5.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
        painter.drawPolyline(m_pointBuffer.data(), count);
        painter.setPen(QPen(colour, 2.5, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
        painter.drawPolyline(m_pointBuffer.data(), count);
        painter.setPen(QPen(canvas, 1.0));
        painter.setBrush(colour);
        for (int k = 0; k < count; ++k) {
            const double r = k == 0 ? dot * 1.5 : dot; // the start is the larger dot
            painter.drawEllipse(m_pointBuffer[static_cast<size_t>(k)], r, r);
        }
    }
    painter.restore();
}

void LatticeView::paintMarkers(QPainter& painter) const
{
    const ZoomPan& v = view();
    const QColor canvas = canvasColour(palette());
    const QColor text = canvasTextColour(palette());
    painter.save();
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setBrush(Qt::NoBrush);
    if (m_hovered && m_hovered != m_selected) {
        painter.setPen(QPen(text, 1.0));
        painter.drawRect(v.toWidget(m_layout.nodeRect(*m_hovered)).adjusted(-1.5, -1.5, 1.5, 1.5));
    }
    for (const int p : m_plausible) {
        const QPointF centre = v.toWidget(m_layout.nodeCentre(p));
        const double r = std::max(5.0, v.scale() * 0.6);
        painter.setPen(QPen(canvas, 3.5));
        painter.drawEllipse(centre, r, r);
        painter.setPen(QPen(text, 1.4, Qt::DashLine));
        painter.drawEllipse(centre, r, r);
    }
    if (m_target) {
        const QPointF centre = v.toWidget(m_layout.nodeCentre(*m_target));
        const double r = std::max(7.0, v.scale() * 0.72);
        painter.setPen(QPen(canvas, 4.5));
        painter.drawEllipse(centre, r, r);
        painter.setPen(QPen(text, 2.0));
        painter.drawEllipse(centre, r, r);
    }
    if (m_selected) {
        // Never smaller than 10 px, so the selection stays visible when zoomed out.
        const QPointF centre = v.toWidget(m_layout.nodeCentre(*m_selected));
        const double half = std::max(5.0, v.scale() * (LatticeLayout::kNodeSize / 2.0 + 0.08));
        const QRectF box(centre - QPointF(half, half), QSizeF(2 * half, 2 * half));
        painter.setPen(QPen(canvas, 5.0));
        painter.drawRect(box);
        painter.setPen(QPen(palette().color(QPalette::Highlight), 2.5));
        painter.drawRect(box);
    }
    painter.restore();
}

void LatticeView::paintLabels(QPainter& painter, const QRectF& visibleScene) const
{
    const ZoomPan& v = view();
    const double size = LatticeLayout::kNodeSize * v.scale();
    if (size < kLabelMinNodePixels)
        return;
    const QColor text = canvasTextColour(palette());
    const QFont labelFont = pixelFont(font(), kLabelFontPixels);
    const double lineHeight = QFontMetricsF(labelFont).height();
    painter.save();
    painter.setFont(labelFont);
    painter.setRenderHint(QPainter::TextAntialiasing);
    for (const auto& block : m_layout.blocks) {
        if (!visibleScene.intersects(block.cells))
            continue;
        for (int index : block.cellNode) {
            if (index < 0 || !visibleScene.intersects(m_layout.nodeRect(index)))
                continue;
            const NodeText& t = labelOf(index);
            const double factor =
                std::min({size * 0.9 / t.labelWidth, size * 0.9 / t.labelHeight, 1.6});
            if (kLabelFontPixels * factor < kMinLabelPixels)
                continue;
            const Node& node = m_nodes[static_cast<size_t>(index)];
            const bool onFill = !node.evaluated || node.passedFilter;
            painter.setPen(
                onFill ? (prefersDarkText(node.colour) ? QColor(Qt::black) : QColor(Qt::white))
                       : text);
            painter.save();
            painter.translate(v.toWidget(m_layout.nodeCentre(index)));
            painter.scale(factor, factor);
            for (size_t line = 0; line < t.label.size(); ++line)
                painter.drawStaticText(
                    QPointF(-t.labelWidth / 2.0,
                            -t.labelHeight / 2.0 + lineHeight * static_cast<double>(line)),
                    t.label[line]);
            painter.restore();
        }
    }
    painter.restore();
}

void LatticeView::paintStatus(QPainter& painter, const QRect& area) const
{
    if (m_statusDirty) {
        m_status = tr("%1 classes · %2 evaluated · wheel: zoom · drag: pan · double-click: reset")
                       .arg(nodeCount())
                       .arg(m_evaluatedCount);
        m_statusDirty = false;
    }
    const double height = QFontMetricsF(font()).height() + 10.0;
    const QRectF box(area.left(), area.bottom() + 1 - height, area.width() - LegendPainter::kWidth,
                     height);
    painter.fillRect(box, canvasColour(palette()));
    painter.setPen(mixColours(canvasColour(palette()), canvasTextColour(palette()), 0.7));
    painter.drawText(box.adjusted(8, 0, -8, 0), Qt::AlignLeft | Qt::AlignVCenter, m_status);
}

void LatticeView::clickedAt(const QPointF& widgetPos)
{
    const int index = nodeAtWidget(widgetPos);
    if (index < 0)
        return;
    m_selected = index;
    update();
    emit nodeSelected(m_space->classes()[static_cast<size_t>(index)].key);
}

void LatticeView::hoveredAt(const QPointF& widgetPos)
{
    const int index = nodeAtWidget(widgetPos);
    const std::optional<int> hovered = index >= 0 ? std::optional<int>(index) : std::nullopt;
    if (hovered == m_hovered)
        return;
    m_hovered = hovered;
    update();
    if (m_hovered)
        emit nodeHovered(m_space->classes()[static_cast<size_t>(*m_hovered)].key);
    else
        emit hoverCleared();
}

void LatticeView::hoverLeft()
{
    if (!m_hovered)
        return;
    m_hovered.reset();
    update();
    emit hoverCleared();
}

bool LatticeView::event(QEvent* event)
{
    if (event->type() == QEvent::ToolTip) {
        auto* help = static_cast<QHelpEvent*>(event);
        const int index = nodeAtWidget(help->pos());
        if (index < 0) {
            QToolTip::hideText();
            event->ignore();
        } else {
            const QRect where = view().toWidget(m_layout.nodeRect(index)).toAlignedRect();
            QToolTip::showText(help->globalPos(), tooltipFor(index), this, where);
        }
        return true;
    }
    return CanvasView::event(event);
}

void LatticeView::changeEvent(QEvent* event)
{
    if (event->type() == QEvent::PaletteChange || event->type() == QEvent::FontChange) {
        rebuildLegend();
        m_colourRevision = -1;
        if (event->type() == QEvent::FontChange) {
            // Label metrics depend on the font; the text is rebuilt lazily.
            for (auto& text : m_text)
                text.reset();
            rebuildBlockLabels();
        }
    }
    CanvasView::changeEvent(event);
}

} // namespace ltlens::widgets
