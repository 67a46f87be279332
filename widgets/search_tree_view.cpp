#include "search_tree_view.h"

#include <algorithm>

#include <QComboBox>
#include <QEvent>
#include <QFontMetricsF>
#include <QHelpEvent>
#include <QPainter>
#include <QToolTip>

namespace ltlens::widgets {

namespace {

constexpr double kFormulaPixels = 12.0;
constexpr double kDetailPixels = 10.0;
constexpr double kTitlePixels = 15.0;
constexpr double kTitleHeight = 28.0; // scene space above each tree for its title
constexpr double kTreeGap = 40.0;
constexpr double kStarRoom = 16.0;      // detail line space kept free for the best star
constexpr double kReadableScale = 0.75; // below this, fitting everything makes text too small
constexpr double kMinTextPixels = 6.0;
const QColor kExtensionColour(0xe0, 0x82, 0x14);

QColor edgeColour(const QPalette& palette, search::StepKind kind, bool chosen)
{
    if (kind == search::StepKind::Extension)
        return kExtensionColour;
    QColor c = canvasTextColour(palette);
    if (!chosen)
        c.setAlphaF(0.45f);
    return c;
}

const char* kindName(search::StepKind kind)
{
    switch (kind) {
    case search::StepKind::Neighbourhood:
        return QT_TRANSLATE_NOOP("SearchTreeView", "neighbourhood");
    case search::StepKind::Expansion:
        return QT_TRANSLATE_NOOP("SearchTreeView", "expansion set");
    case search::StepKind::Extension:
        return QT_TRANSLATE_NOOP("SearchTreeView", "extension step");
    }
    return "";
}

} // namespace

SearchTreeView::SearchTreeView(QWidget* parent)
    : CanvasView(parent)
{
    const double formulaHeight = QFontMetricsF(pixelFont(font(), kFormulaPixels)).height();
    const double detailHeight = QFontMetricsF(pixelFont(font(), kDetailPixels)).height();
    m_metrics.boxHeight = 2.0 * formulaHeight + detailHeight + 8.0;
    m_startChoice = new QComboBox(this);
    m_startChoice->addItem(tr("All starts"), kAllStarts);
    m_startChoice->setToolTip(tr("Show every start's tree, or one"));
    m_startChoice->setSizeAdjustPolicy(QComboBox::AdjustToContents);
    m_startChoice->move(8, 8);
    m_startChoice->adjustSize();
    connect(m_startChoice, &QComboBox::activated, this,
            [this](int index) { setCurrentStart(m_startChoice->itemData(index).toInt()); });
    rebuildLegend();
}

SearchTreeView::~SearchTreeView() = default;

void SearchTreeView::setNames(std::vector<std::string> predicateNames)
{
    m_names = std::move(predicateNames);
}

void SearchTreeView::clear()
{
    m_plausible.clear();
    m_trees.clear();
    m_selected.reset();
    m_scale.reset();
    m_startChoice->clear();
    m_startChoice->addItem(tr("All starts"), kAllStarts);
    m_currentStart = kAllStarts;
    m_startChoice->adjustSize();
    restack();
    resetView();
}

SearchTreeView::Tree& SearchTreeView::treeFor(int start)
{
    auto it = m_trees.find(start);
    if (it != m_trees.end())
        return it->second;
    Tree& tree = m_trees[start];
    tree.tree = SearchTree(start);
    tree.title.setTextFormat(Qt::PlainText);
    // Keep the combo box sorted by start.
    int row = 1;
    while (row < m_startChoice->count() && m_startChoice->itemData(row).toInt() < start)
        ++row;
    m_startChoice->insertItem(row, tr("Start %1").arg(start + 1), start);
    m_startChoice->adjustSize();
    return tree;
}

void SearchTreeView::measureNodes(Tree& tree, size_t first, size_t last)
{
    const QFontMetricsF formula(pixelFont(font(), kFormulaPixels));
    const QFontMetricsF detail(pixelFont(font(), kDetailPixels));
    auto& nodes = tree.tree.nodes();
    tree.eventually.resize(nodes.size());
    tree.globally.resize(nodes.size());
    tree.details.resize(nodes.size());
    for (size_t k = first; k < std::min(last, nodes.size()); ++k) {
        auto& node = nodes[k];
        for (QStaticText* text : {&tree.eventually[k], &tree.globally[k], &tree.details[k]}) {
            text->setTextFormat(Qt::PlainText);
            text->setPerformanceHint(QStaticText::AggressiveCaching);
        }
        tree.eventually[k].setText(node.eventually);
        tree.globally[k].setText(node.globally);
        tree.details[k].setText(node.detail);
        node.textWidth = std::max({formula.horizontalAdvance(node.eventually),
                                   formula.horizontalAdvance(node.globally),
                                   detail.horizontalAdvance(node.detail) + kStarRoom});
    }
}

void SearchTreeView::addStep(int start, const search::StepRecord& step,
                             const std::vector<search::CandidateEvaluation>& candidates)
{
    Tree& tree = treeFor(start);
    const size_t before = tree.tree.nodes().size();
    const int parent = tree.tree.addStep(step, candidates, m_names);
    for (const auto& candidate : candidates) {
        m_scale.include(candidate.rankedScore());
        m_scale.setScoreName(scoreName(candidate));
    }
    measureNodes(tree, before, tree.tree.nodes().size());
    // The parent's own evaluation may have arrived with this step and changed its text.
    if (parent >= 0 && static_cast<size_t>(parent) < before)
        measureNodes(tree, static_cast<size_t>(parent), static_cast<size_t>(parent) + 1);
    tree.title.setText(tr("Start %1 · %2 nodes").arg(start + 1).arg(tree.tree.nodes().size()));
    tree.tree.layout(m_metrics);
    restack();
}

void SearchTreeView::setMove(int start, const logic::CanonicalKey& from,
                             const logic::CanonicalKey& to)
{
    auto it = m_trees.find(start);
    if (it == m_trees.end() || !it->second.tree.markMove(from, to))
        return;
    it->second.tree.layout(m_metrics); // chosen edges move to the thick path
    update();
}

void SearchTreeView::setPlausible(const std::vector<logic::CanonicalKey>& keys)
{
    std::unordered_set<logic::CanonicalKey, logic::CanonicalKeyHash> set(keys.begin(), keys.end());
    if (set == m_plausible)
        return;
    m_plausible = std::move(set);
    update();
}

void SearchTreeView::setBest(int start, const logic::CanonicalKey& key)
{
    auto it = m_trees.find(start);
    if (it == m_trees.end())
        return;
    it->second.tree.markBest(key);
    update();
}

void SearchTreeView::select(const logic::CanonicalKey& key)
{
    m_selected = key;
    update();
}

void SearchTreeView::clearSelection()
{
    m_selected.reset();
    update();
}

void SearchTreeView::setCurrentStart(int start)
{
    const int row = m_startChoice->findData(start);
    if (row < 0 && start != kAllStarts)
        treeFor(start); // an empty tree for a start that has not reported yet
    m_startChoice->setCurrentIndex(std::max(0, m_startChoice->findData(start)));
    if (start == m_currentStart)
        return;
    m_currentStart = start;
    restack();
    resetView();
    emit currentStartChanged(start);
}

std::vector<int> SearchTreeView::starts() const
{
    std::vector<int> out;
    for (const auto& entry : m_trees)
        out.push_back(entry.first);
    return out;
}

void SearchTreeView::setColourRange(double minLogWkl, double maxLogWkl)
{
    m_scale.setRange(minLogWkl, maxLogWkl);
    update();
}

void SearchTreeView::setAutomaticColourRange()
{
    m_scale.setAutomatic();
    for (const auto& entry : m_trees)
        for (const auto& node : entry.second.tree.nodes())
            if (node.evaluated)
                m_scale.include(node.wkl);
    update();
}

const SearchTree* SearchTreeView::tree(int start) const
{
    auto it = m_trees.find(start);
    return it == m_trees.end() ? nullptr : &it->second.tree;
}

int SearchTreeView::nodeCount() const
{
    int count = 0;
    for (const auto& entry : m_trees)
        count += static_cast<int>(entry.second.tree.nodes().size());
    return count;
}

std::optional<QRectF> SearchTreeView::nodeRect(int start, int node) const
{
    auto it = m_trees.find(start);
    if (it == m_trees.end() || !it->second.shown || node < 0 ||
        node >= static_cast<int>(it->second.tree.nodes().size()))
        return std::nullopt;
    const QRectF box =
        it->second.tree.nodes()[static_cast<size_t>(node)].box.translated(it->second.origin);
    return view().toWidget(box);
}

bool SearchTreeView::isHighlighted(int start, int node) const
{
    const SearchTree* t = tree(start);
    if (!t || !m_selected || node < 0 || node >= static_cast<int>(t->nodes().size()))
        return false;
    return t->nodes()[static_cast<size_t>(node)].key == *m_selected;
}

void SearchTreeView::restack()
{
    m_bounds = QRectF();
    double top = 0.0;
    for (auto& [start, tree] : m_trees) {
        tree.shown = m_currentStart == kAllStarts || m_currentStart == start;
        if (!tree.shown || tree.tree.nodes().empty())
            continue;
        const QRectF bounds = tree.tree.bounds();
        tree.origin = QPointF(0.0, top + kTitleHeight - bounds.top());
        m_bounds |=
            QRectF(0.0, top, std::max(bounds.right(), 200.0), kTitleHeight + bounds.height());
        top += kTitleHeight + bounds.height() + kTreeGap;
    }
    contentBoundsChanged();
}

QMargins SearchTreeView::overlayMargins() const
{
    return {0, m_startChoice->geometry().bottom() + 6, static_cast<int>(LegendPainter::kWidth), 0};
}

void SearchTreeView::fitContent(ZoomPan& fitted, const QRectF& viewport) const
{
    // Fitting a tall tree whole would shrink its boxes to dots; below a readable scale the view
    // shows the top of the trees at that scale instead, and the user pans down.
    const QRectF b = contentBounds();
    if (b.isEmpty() || viewport.isEmpty()) {
        fitted.fit(b, viewport, 1.25);
        return;
    }
    const double whole =
        std::min({viewport.width() / b.width(), viewport.height() / b.height(), 1.25});
    if (whole >= kReadableScale) {
        fitted.fit(b, viewport, 1.25);
        return;
    }
    const double scale = std::clamp(viewport.width() / b.width(), kReadableScale, 1.0);
    fitted.set(scale, viewport.topLeft() - b.topLeft() * scale);
}

void SearchTreeView::rebuildLegend()
{
    const QPalette& pal = palette();
    m_legend = {
        {LegendEntry::Symbol::Line, edgeColour(pal, search::StepKind::Neighbourhood, true),
         tr("neighbourhood")},
        {LegendEntry::Symbol::DashedLine, edgeColour(pal, search::StepKind::Expansion, true),
         tr("expansion set")},
        {LegendEntry::Symbol::Line, kExtensionColour, tr("extension step")},
        {LegendEntry::Symbol::ThickLine, canvasTextColour(pal), tr("chosen move")},
        {LegendEntry::Symbol::Star, canvasTextColour(pal), tr("best (bold border)")},
        {LegendEntry::Symbol::DashedLine, canvasTextColour(pal), tr("plausible (dashed frame)")},
        {LegendEntry::Symbol::Filled, notEvaluatedColour(pal), tr("not evaluated")},
        {LegendEntry::Symbol::Hollow, viridis(0.5), tr("failed return filter")},
        {LegendEntry::Symbol::Outline, pal.color(QPalette::Highlight), tr("selected class")},
    };
}

void SearchTreeView::paintContent(QPainter& painter, const QRect& area)
{
    const QColor canvas = canvasColour(palette());
    painter.fillRect(area, canvas);
    const QRectF legend(area.right() + 1 - LegendPainter::kWidth, area.top(), LegendPainter::kWidth,
                        area.height());
    if (nodeCount() == 0) {
        painter.setPen(canvasTextColour(palette()));
        painter.drawText(QRectF(area).adjusted(0, 0, -LegendPainter::kWidth, 0), Qt::AlignCenter,
                         tr("No search steps yet"));
    } else {
        const ZoomPan& v = view();
        const QRectF visibleScene = v.toScene(QRectF(area));
        for (const auto& [start, tree] : m_trees) {
            if (!tree.shown || tree.tree.nodes().empty())
                continue;
            if (!visibleScene.intersects(
                    tree.tree.bounds().translated(tree.origin).adjusted(0, -kTitleHeight, 0, 0)))
                continue;
            painter.save();
            painter.setWorldTransform(QTransform::fromTranslate(tree.origin.x(), tree.origin.y()) *
                                      v.transform());
            paintTree(painter, tree, visibleScene.translated(-tree.origin));
            painter.restore();
        }
    }
    LegendPainter::paint(painter, legend, m_scale, m_legend, palette());
}

void SearchTreeView::paintTree(QPainter& painter, const Tree& tree, const QRectF& visible) const
{
    const double scale = view().scale();
    const QPalette& pal = palette();
    const QColor canvas = canvasColour(pal);
    const QColor text = canvasTextColour(pal);
    const QColor grey = notEvaluatedColour(pal);
    const QColor highlight = pal.color(QPalette::Highlight);
    const auto& nodes = tree.tree.nodes();

    if (kTitlePixels * scale >= kMinTextPixels) {
        QFont title = pixelFont(font(), kTitlePixels);
        title.setBold(true);
        painter.setFont(title);
        painter.setPen(text);
        painter.drawStaticText(QPointF(0.0, tree.tree.bounds().top() - kTitleHeight + 2.0),
                               tree.title);
    }

    // Edges first, chosen moves last so they stay on top.
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setBrush(Qt::NoBrush);
    for (bool chosen : {false, true}) {
        for (auto kind : {search::StepKind::Neighbourhood, search::StepKind::Expansion,
                          search::StepKind::Extension}) {
            const QPainterPath& path = tree.tree.edges(kind, chosen);
            if (path.isEmpty())
                continue;
            QPen pen(edgeColour(pal, kind, chosen), chosen ? 3.5 : 1.2);
            pen.setCosmetic(true); // pixels, whatever the zoom
            if (kind == search::StepKind::Expansion)
                pen.setStyle(Qt::DashLine);
            painter.setPen(pen);
            painter.drawPath(path);
        }
    }
    painter.setRenderHint(QPainter::Antialiasing, false);

    const double boxPixels = m_metrics.boxHeight * scale;
    const bool drawText = boxPixels >= 14.0;
    const QFont formulaFont = pixelFont(font(), kFormulaPixels);
    const QFont detailFont = pixelFont(font(), kDetailPixels);
    const double formulaHeight = QFontMetricsF(formulaFont).height();
    QPen border(text, 1.0);
    border.setCosmetic(true);
    for (size_t k = 0; k < nodes.size(); ++k) {
        const auto& node = nodes[k];
        if (!visible.intersects(node.box))
            continue;
        const bool filled = !node.evaluated || node.passedFilter;
        const QColor colour = node.evaluated ? m_scale.colour(node.wkl) : grey;
        painter.fillRect(node.box, filled ? colour : canvas);
        if (!filled) {
            // Hollow: the wKL colour as a wide frame around the background.
            QPen frame(colour, std::max(3.0, 4.0 * scale));
            frame.setCosmetic(true);
            frame.setJoinStyle(Qt::MiterJoin);
            painter.setPen(frame);
            painter.drawRect(
                node.box.adjusted(1.5 / scale, 1.5 / scale, -1.5 / scale, -1.5 / scale));
        }
        const bool highlighted = m_selected && node.key == *m_selected;
        if (node.best || highlighted) {
            QPen pen(highlighted ? highlight : text, node.best && !highlighted ? 2.5 : 3.0);
            pen.setCosmetic(true);
            painter.setPen(pen);
            const double out = 2.0 / scale;
            painter.drawRect(node.box.adjusted(-out, -out, out, out));
        } else if (boxPixels >= 6.0) {
            QColor edge = text;
            edge.setAlphaF(0.25f);
            border.setColor(edge);
            painter.setPen(border);
            painter.drawRect(node.box);
        }
        if (m_plausible.contains(node.key)) {
            QPen dashed(text, 1.3, Qt::DashLine);
            dashed.setCosmetic(true);
            painter.setPen(dashed);
            const double out = 5.0 / scale;
            painter.drawRect(node.box.adjusted(-out, -out, out, out));
        }
        if (!drawText)
            continue;
        const QColor ink =
            filled ? (prefersDarkText(colour) ? QColor(Qt::black) : QColor(Qt::white)) : text;
        painter.setPen(ink);
        const QPointF origin = node.box.topLeft() + QPointF(m_metrics.padding, 4.0);
        painter.setFont(formulaFont);
        painter.drawStaticText(origin, tree.eventually[k]);
        painter.drawStaticText(origin + QPointF(0.0, formulaHeight), tree.globally[k]);
        painter.setFont(detailFont);
        painter.drawStaticText(origin + QPointF(0.0, 2.0 * formulaHeight), tree.details[k]);
        if (node.best) {
            painter.setFont(formulaFont);
            painter.drawText(QRectF(node.box.right() - kStarRoom - 4.0,
                                    origin.y() + 2.0 * formulaHeight - 2.0, kStarRoom,
                                    node.box.bottom() - origin.y() - 2.0 * formulaHeight),
                             Qt::AlignCenter, QStringLiteral("★"));
        }
    }
}

std::optional<SearchTreeView::Hit> SearchTreeView::nodeAtWidget(const QPointF& widgetPos) const
{
    if (widgetPos.x() >= width() - LegendPainter::kWidth)
        return std::nullopt;
    const QPointF scene = view().toScene(widgetPos);
    for (const auto& [start, tree] : m_trees) {
        if (!tree.shown)
            continue;
        const QPointF local = scene - tree.origin;
        if (!tree.tree.bounds().contains(local))
            continue;
        const auto& nodes = tree.tree.nodes();
        for (size_t k = 0; k < nodes.size(); ++k)
            if (nodes[k].box.contains(local))
                return Hit{start, static_cast<int>(k)};
    }
    return std::nullopt;
}

QString SearchTreeView::tooltipFor(const Hit& hit) const
{
    const auto& node = m_trees.at(hit.start).tree.nodes()[static_cast<size_t>(hit.node)];
    QString tip = QStringLiteral("<b>%1</b><br>").arg(node.formula.toHtmlEscaped());
    if (node.evaluated) {
        tip += tr("%1 %2 · return %3<br>")
                   .arg(m_scale.scoreName(), formatWkl(node.wkl),
                        formatMeasured(node.expectedReturn, 'g', 4));
        tip += node.passedFilter ? tr("passed the return filter")
                                 : tr("<b>failed the return filter</b>");
    } else {
        tip += tr("not evaluated");
    }
    tip += node.parent < 0
               ? tr("<br>start %1, root").arg(hit.start + 1)
               : tr("<br>start %1, from the %2").arg(hit.start + 1).arg(tr(kindName(node.via)));
    if (node.chosen)
        tip += tr("<br>the search moved here");
    if (node.best)
        tip += tr("<br><b>best of this start</b>");
    if (m_plausible.contains(node.key))
        tip += tr("<br>plausible: not significantly worse than the run's best");
    return tip;
}

void SearchTreeView::clickedAt(const QPointF& widgetPos)
{
    const auto hit = nodeAtWidget(widgetPos);
    if (!hit)
        return;
    const logic::CanonicalKey key =
        m_trees.at(hit->start).tree.nodes()[static_cast<size_t>(hit->node)].key;
    m_selected = key;
    update();
    emit nodeSelected(key);
}

bool SearchTreeView::event(QEvent* event)
{
    if (event->type() == QEvent::ToolTip) {
        auto* help = static_cast<QHelpEvent*>(event);
        const auto hit = nodeAtWidget(help->pos());
        if (!hit) {
            QToolTip::hideText();
            event->ignore();
        } else {
            QToolTip::showText(help->globalPos(), tooltipFor(*hit), this,
                               nodeRect(hit->start, hit->node).value_or(QRectF()).toAlignedRect());
        }
        return true;
    }
    return CanvasView::event(event);
}

void SearchTreeView::changeEvent(QEvent* event)
{
    if (event->type() == QEvent::PaletteChange)
        rebuildLegend();
    if (event->type() == QEvent::FontChange) {
        const double formulaHeight = QFontMetricsF(pixelFont(font(), kFormulaPixels)).height();
        const double detailHeight = QFontMetricsF(pixelFont(font(), kDetailPixels)).height();
        m_metrics.boxHeight = 2.0 * formulaHeight + detailHeight + 8.0;
        for (auto& entry : m_trees) {
            measureNodes(entry.second, 0, entry.second.tree.nodes().size());
            entry.second.tree.layout(m_metrics);
        }
        restack();
    }
    CanvasView::changeEvent(event);
}

} // namespace ltlens::widgets
