#include "search_tree_view.h"

#include <algorithm>

#include <QComboBox>
#include <QContextMenuEvent>
#include <QEvent>
#include <QFontMetricsF>
#include <QHelpEvent>
#include <QMenu>
#include <QPainter>
#include <QSignalBlocker>
#include <QToolButton>
#include <QToolTip>

namespace ltlens::widgets {

namespace {

constexpr double kFormulaPixels = 12.0;
constexpr double kDetailPixels = 10.0;
constexpr double kTitlePixels = 15.0;
constexpr double kTitleHeight = 28.0; // scene space above each tree for its title
constexpr double kTreeGap = 40.0;
constexpr double kStarRoom = 16.0;      // detail line space kept free for the best star
constexpr double kReadablePoints = 9.0; // formula labels in focus stay at least this large
constexpr double kMinTextPixels = 6.0;
constexpr double kOverviewWidth = 200.0; // at most, in pixels
constexpr double kOverviewHeight = 130.0;
constexpr double kOverviewPadding = 4.0;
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
    const auto toggle = [this](const QString& text, const QString& tip) {
        auto* button = new QToolButton(this);
        button->setText(text);
        button->setToolTip(tip);
        button->setCheckable(true);
        button->setChecked(true);
        return button;
    };
    m_foldButton = toggle(tr("Fold"), tr("Fold each step's unchosen candidates into one box"));
    m_foldButton->setObjectName(QStringLiteral("foldUnchosen"));
    m_followButton = toggle(tr("Follow"), tr("Keep the newest step in view at a readable size"));
    m_followButton->setObjectName(QStringLiteral("followNewest"));
    connect(m_foldButton, &QToolButton::toggled, this, &SearchTreeView::setFoldUnchosen);
    connect(m_followButton, &QToolButton::toggled, this, &SearchTreeView::setFollowNewest);
    placeControls();
    rebuildLegend();
}

void SearchTreeView::placeControls()
{
    m_startChoice->adjustSize();
    const QRect combo = m_startChoice->geometry();
    int x = combo.right() + 6;
    for (QToolButton* button : {m_foldButton, m_followButton}) {
        button->adjustSize();
        button->setGeometry(x, combo.top(), button->sizeHint().width(), combo.height());
        x += button->width() + 4;
    }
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
    m_newestStart = -1;
    placeControls();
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
    tree.tree.resetFolding(m_foldUnchosen);
    // The selected class and the plausible ones never hide in a fold.
    tree.tree.setKeepVisible([this](const SearchTreeNode& node) {
        return (m_selected && node.key == *m_selected) || m_plausible.contains(node.key);
    });
    tree.title.setTextFormat(Qt::PlainText);
    // Keep the combo box sorted by start.
    int row = 1;
    while (row < m_startChoice->count() && m_startChoice->itemData(row).toInt() < start)
        ++row;
    m_startChoice->insertItem(row, tr("Start %1").arg(start + 1), start);
    placeControls();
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
    m_newestStart = start;
    relayout();
}

void SearchTreeView::relayout()
{
    for (auto& [start, tree] : m_trees) {
        tree.tree.layout(m_metrics);
        const auto total = static_cast<int>(tree.tree.nodes().size());
        const int shown = tree.tree.visibleCount();
        tree.title.setText(
            shown == total
                ? tr("Start %1 · %2 nodes").arg(start + 1).arg(total)
                : tr("Start %1 · %2 nodes, %3 shown").arg(start + 1).arg(total).arg(shown));
    }
    restack();
}

void SearchTreeView::setFoldUnchosen(bool fold)
{
    m_foldUnchosen = fold;
    const QSignalBlocker block(m_foldButton);
    m_foldButton->setChecked(fold);
    for (auto& entry : m_trees)
        entry.second.tree.resetFolding(fold);
    relayout();
    resetView();
}

void SearchTreeView::setCollapsed(int start, int node, bool collapsed)
{
    auto it = m_trees.find(start);
    if (it == m_trees.end())
        return;
    it->second.tree.setCollapsed(node, collapsed);
    relayout();
}

void SearchTreeView::setOthersShown(int start, int node, bool shown)
{
    auto it = m_trees.find(start);
    if (it == m_trees.end())
        return;
    it->second.tree.setOthersShown(node, shown);
    relayout();
}

void SearchTreeView::setFollowNewest(bool follow)
{
    m_followNewest = follow;
    const QSignalBlocker block(m_followButton);
    m_followButton->setChecked(follow);
    resetView();
}

double SearchTreeView::formulaPixels() const
{
    return kFormulaPixels * view().scale();
}

double SearchTreeView::readableScale() const
{
    return kReadablePoints * logicalDpiY() / 72.0 / kFormulaPixels;
}

void SearchTreeView::setMove(int start, const logic::CanonicalKey& from,
                             const logic::CanonicalKey& to)
{
    auto it = m_trees.find(start);
    if (it == m_trees.end() || !it->second.tree.markMove(from, to))
        return;
    relayout(); // chosen edges move to the thick path, and chosen nodes out of folds
}

void SearchTreeView::setPlausible(const std::vector<logic::CanonicalKey>& keys)
{
    std::unordered_set<logic::CanonicalKey, logic::CanonicalKeyHash> set(keys.begin(), keys.end());
    if (set == m_plausible)
        return;
    m_plausible = std::move(set);
    relayout();
}

void SearchTreeView::setBest(int start, const logic::CanonicalKey& key)
{
    auto it = m_trees.find(start);
    if (it == m_trees.end())
        return;
    it->second.tree.markBest(key);
    relayout();
}

void SearchTreeView::select(const logic::CanonicalKey& key)
{
    m_selected = key;
    relayout(); // a selected class leaves its fold
}

void SearchTreeView::clearSelection()
{
    m_selected.reset();
    relayout();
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
    const auto& n = it->second.tree.nodes()[static_cast<size_t>(node)];
    if (!n.visible)
        return std::nullopt;
    return view().toWidget(n.box.translated(it->second.origin));
}

std::optional<QRectF> SearchTreeView::foldRect(int start, int fold) const
{
    auto it = m_trees.find(start);
    if (it == m_trees.end() || !it->second.shown || fold < 0 ||
        fold >= static_cast<int>(it->second.tree.folds().size()))
        return std::nullopt;
    return view().toWidget(
        it->second.tree.folds()[static_cast<size_t>(fold)].box.translated(it->second.origin));
}

std::optional<QRectF> SearchTreeView::overviewRect() const
{
    const auto o = overview(rect());
    return o ? std::optional<QRectF>(o->frame) : std::nullopt;
}

std::optional<QRectF> SearchTreeView::overviewNodeRect(int start, int node) const
{
    const auto o = overview(rect());
    auto it = m_trees.find(start);
    if (!o || it == m_trees.end() || !it->second.shown || node < 0 ||
        node >= static_cast<int>(it->second.tree.nodes().size()))
        return std::nullopt;
    const auto& n = it->second.tree.nodes()[static_cast<size_t>(node)];
    if (!n.visible)
        return std::nullopt;
    const QRectF box = n.box.translated(it->second.origin);
    return QRectF(box.topLeft() * o->scale + o->offset, box.size() * o->scale);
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
    const int controls =
        std::max({m_startChoice->geometry().bottom(), m_foldButton->geometry().bottom(),
                  m_followButton->geometry().bottom()});
    return {0, controls + 6, static_cast<int>(LegendPainter::kWidth), 0};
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
    const double readable = readableScale();
    const double whole =
        std::min({viewport.width() / b.width(), viewport.height() / b.height(), 1.25});
    if (whole >= readable) {
        fitted.fit(b, viewport, 1.25);
        return;
    }
    // Following: the newest step's node near the top left, its candidates to the right and below,
    // clear of the overview in the bottom-left corner.
    if (const auto focus = m_followNewest ? followedPoint() : std::nullopt) {
        const QPointF at =
            viewport.topLeft() + QPointF(0.15 * viewport.width(), 0.3 * viewport.height());
        fitted.set(readable, at - *focus * readable);
        return;
    }
    const double scale =
        std::clamp(viewport.width() / b.width(), readable, std::max(readable, 1.0));
    fitted.set(scale, viewport.topLeft() - b.topLeft() * scale);
}

std::optional<QPointF> SearchTreeView::followedPoint() const
{
    auto it = m_trees.find(m_newestStart);
    if (it == m_trees.end() || !it->second.shown)
        return std::nullopt;
    const int node = it->second.tree.newestParent();
    if (node < 0)
        return std::nullopt;
    const auto& n = it->second.tree.nodes()[static_cast<size_t>(node)];
    if (!n.visible)
        return std::nullopt;
    return it->second.origin + QPointF(n.box.left(), n.box.center().y());
}

std::optional<SearchTreeView::Overview> SearchTreeView::overview(const QRect& area) const
{
    const QRectF b = m_bounds;
    if (b.isEmpty())
        return std::nullopt;
    const QRectF visible =
        QRectF(area).adjusted(0, overlayMargins().top(), -LegendPainter::kWidth, 0);
    if (visible.adjusted(-1, -1, 1, 1).contains(view().toWidget(b)))
        return std::nullopt; // everything is in view already
    const double maxWidth = std::min(kOverviewWidth, 0.35 * visible.width());
    const double maxHeight = std::min(kOverviewHeight, 0.4 * visible.height());
    const double scale = std::min(maxWidth / b.width(), maxHeight / b.height());
    const QSizeF size = b.size() * scale + QSizeF(2 * kOverviewPadding, 2 * kOverviewPadding);
    const QRectF frame(visible.left() + 8.0, visible.bottom() - 8.0 - size.height(), size.width(),
                       size.height());
    const QPointF offset =
        frame.topLeft() + QPointF(kOverviewPadding, kOverviewPadding) - b.topLeft() * scale;
    return Overview{frame, scale, offset};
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
        if (const auto o = overview(area))
            paintOverview(painter, *o, visibleScene);
    }
    LegendPainter::paint(painter, legend, m_scale, m_legend, palette());
}

void SearchTreeView::paintOverview(QPainter& painter, const Overview& o,
                                   const QRectF& visibleScene) const
{
    const QPalette& pal = palette();
    painter.save();
    QColor back = pal.color(QPalette::Window);
    back.setAlphaF(0.85f);
    painter.setPen(QPen(pal.color(QPalette::Mid), 1.0));
    painter.setBrush(back);
    painter.drawRect(o.frame);
    painter.setClipRect(o.frame);
    painter.setPen(Qt::NoPen);
    const auto toOverview = [&](const QRectF& scene) {
        QRectF r(scene.topLeft() * o.scale + o.offset, scene.size() * o.scale);
        r.setWidth(std::max(r.width(), 1.0));
        r.setHeight(std::max(r.height(), 1.0));
        return r;
    };
    const QColor grey = notEvaluatedColour(pal);
    for (const auto& [start, tree] : m_trees) {
        if (!tree.shown)
            continue;
        for (const auto& node : tree.tree.nodes())
            if (node.visible)
                painter.fillRect(toOverview(node.box.translated(tree.origin)),
                                 node.evaluated ? m_scale.colour(node.wkl) : grey);
        for (const auto& fold : tree.tree.folds())
            painter.fillRect(toOverview(fold.box.translated(tree.origin)), grey);
    }
    // The part the main view shows.
    painter.setBrush(Qt::NoBrush);
    painter.setPen(QPen(pal.color(QPalette::Highlight), 1.5));
    painter.drawRect(
        QRectF(visibleScene.topLeft() * o.scale + o.offset, visibleScene.size() * o.scale)
            .intersected(o.frame.adjusted(1, 1, -1, -1)));
    painter.restore();
}

void SearchTreeView::paintFold(QPainter& painter, const SearchTreeFold& fold, double scale) const
{
    const QPalette& pal = palette();
    const QColor text = canvasTextColour(pal);
    const QColor fill = fold.anyPassed ? m_scale.colour(fold.bestScore) : notEvaluatedColour(pal);
    QColor faded = fill;
    faded.setAlphaF(0.35f);
    painter.fillRect(fold.box, faded);
    QPen dashed(text, 1.0, Qt::DotLine);
    dashed.setCosmetic(true);
    painter.setPen(dashed);
    painter.drawRect(fold.box);
    if (m_metrics.boxHeight * scale < 14.0)
        return;
    painter.setPen(text);
    painter.setFont(pixelFont(font(), kDetailPixels));
    QString label = tr("+%n folded", nullptr, static_cast<int>(fold.members.size()));
    if (fold.anyPassed)
        label += QLatin1Char('\n') +
                 tr("best %1 %2").arg(m_scale.scoreName(), formatWkl(fold.bestScore));
    label += QLatin1Char('\n') + tr("click to show");
    painter.drawText(fold.box.adjusted(m_metrics.padding, 2.0, -2.0, -2.0),
                     Qt::AlignLeft | Qt::AlignVCenter, label);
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
    if (!tree.tree.foldEdges().isEmpty()) {
        QPen pen(edgeColour(pal, search::StepKind::Neighbourhood, false), 1.2, Qt::DotLine);
        pen.setCosmetic(true);
        painter.setPen(pen);
        painter.drawPath(tree.tree.foldEdges());
    }
    painter.setRenderHint(QPainter::Antialiasing, false);
    for (const auto& fold : tree.tree.folds())
        if (visible.intersects(fold.box))
            paintFold(painter, fold, scale);

    const double boxPixels = m_metrics.boxHeight * scale;
    const bool drawText = boxPixels >= 14.0;
    const QFont formulaFont = pixelFont(font(), kFormulaPixels);
    const QFont detailFont = pixelFont(font(), kDetailPixels);
    const double formulaHeight = QFontMetricsF(formulaFont).height();
    QPen border(text, 1.0);
    border.setCosmetic(true);
    for (size_t k = 0; k < nodes.size(); ++k) {
        const auto& node = nodes[k];
        if (!node.visible || !visible.intersects(node.box))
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
        if (node.hiddenBelow > 0) {
            // A collapsed subtree: its size in the gap to the right, where its edges would start.
            painter.setPen(text);
            painter.setFont(detailFont);
            painter.drawText(QRectF(node.box.right() + 3.0, node.box.top(),
                                    m_metrics.columnGap - 4.0, node.box.height()),
                             Qt::AlignLeft | Qt::AlignVCenter,
                             QStringLiteral("▸%1").arg(node.hiddenBelow));
        }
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
            if (nodes[k].visible && nodes[k].box.contains(local))
                return Hit{start, static_cast<int>(k), false};
        const auto& folds = tree.tree.folds();
        for (size_t k = 0; k < folds.size(); ++k)
            if (folds[k].box.contains(local))
                return Hit{start, static_cast<int>(k), true};
    }
    return std::nullopt;
}

QString SearchTreeView::tooltipFor(const Hit& hit) const
{
    if (hit.fold) {
        const auto& fold = m_trees.at(hit.start).tree.folds()[static_cast<size_t>(hit.node)];
        QString tip = tr("%n candidates of this step that the search did not move to", nullptr,
                         static_cast<int>(fold.members.size()));
        if (fold.anyPassed)
            tip += tr("<br>best: %1 %2").arg(m_scale.scoreName(), formatWkl(fold.bestScore));
        return tip + tr("<br>Click to show them; the context menu folds them again.");
    }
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
    if (const auto o = overview(rect()); o && o->frame.contains(widgetPos)) {
        centreView((widgetPos - o->offset) / o->scale);
        return;
    }
    const auto hit = nodeAtWidget(widgetPos);
    if (!hit)
        return;
    if (hit->fold) {
        const int parent =
            m_trees.at(hit->start).tree.folds()[static_cast<size_t>(hit->node)].parent;
        setOthersShown(hit->start, parent, true);
        return;
    }
    const logic::CanonicalKey key =
        m_trees.at(hit->start).tree.nodes()[static_cast<size_t>(hit->node)].key;
    m_selected = key;
    update();
    emit nodeSelected(key);
}

void SearchTreeView::contextMenuEvent(QContextMenuEvent* event)
{
    QMenu menu(this);
    const auto hit = nodeAtWidget(event->pos());
    if (hit) {
        const SearchTree& tree = m_trees.at(hit->start).tree;
        const int index =
            hit->fold ? tree.folds()[static_cast<size_t>(hit->node)].parent : hit->node;
        const auto& node = tree.nodes()[static_cast<size_t>(index)];
        const int start = hit->start;
        if (!node.children.empty()) {
            if (node.collapsed)
                menu.addAction(tr("Expand subtree"), this,
                               [this, start, index] { setCollapsed(start, index, false); });
            else
                menu.addAction(tr("Collapse subtree"), this,
                               [this, start, index] { setCollapsed(start, index, true); });
            if (m_foldUnchosen && !node.collapsed)
                menu.addAction(node.othersShown ? tr("Fold this step's unchosen candidates")
                                                : tr("Show this step's folded candidates"),
                               this, [this, start, index, shown = !node.othersShown] {
                                   setOthersShown(start, index, shown);
                               });
        }
        menu.addSeparator();
    }
    QAction* fold = menu.addAction(tr("Fold unchosen candidates everywhere"), this,
                                   &SearchTreeView::setFoldUnchosen);
    fold->setCheckable(true);
    fold->setChecked(m_foldUnchosen);
    QAction* follow =
        menu.addAction(tr("Follow the newest step"), this, &SearchTreeView::setFollowNewest);
    follow->setCheckable(true);
    follow->setChecked(m_followNewest);
    menu.exec(event->globalPos());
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
        for (auto& entry : m_trees)
            measureNodes(entry.second, 0, entry.second.tree.nodes().size());
        relayout();
        placeControls();
    }
    CanvasView::changeEvent(event);
}

} // namespace ltlens::widgets
