#include "search_tree.h"

#include "colormap.h"
#include "logic/printers.h"

#include <algorithm>
#include <functional>

#include <QObject>

namespace ltlens::widgets {

namespace {

QString formulaOf(const search::CandidateEvaluation& c, const std::vector<std::string>& names)
{
    // Callers that fill only the key and spec still get a readable node.
    if (c.canonical.predicateCount() == static_cast<int>(names.size()) && !names.empty())
        return QString::fromStdString(logic::toUnicode(c.canonical, names));
    if (!c.spec.empty())
        return QString::fromStdString(c.spec);
    return QString::fromStdString(c.key.toHex());
}

} // namespace

int SearchTree::addNode(const logic::CanonicalKey& key, int parent, search::StepKind via,
                        const QString& formula)
{
    SearchTreeNode node;
    node.key = key;
    node.parent = parent;
    node.via = via;
    node.formula = formula;
    // "◇(a ∧ b) ∧ □(c)": break before the second part so that boxes stay narrow.
    const qsizetype at = formula.indexOf(QStringLiteral(") ∧ □("));
    node.eventually = at < 0 ? formula : formula.left(at + 1);
    node.globally = at < 0 ? QString() : formula.mid(at + 2);
    node.detail = QObject::tr("not evaluated");
    const int index = static_cast<int>(m_nodes.size());
    if (parent >= 0) {
        node.depth = m_nodes[static_cast<size_t>(parent)].depth + 1;
        m_nodes[static_cast<size_t>(parent)].children.push_back(index);
    } else {
        m_roots.push_back(index);
    }
    m_nodes.push_back(std::move(node));
    return index;
}

void SearchTree::setEvaluation(SearchTreeNode& node, const search::CandidateEvaluation& evaluation)
{
    node.evaluated = true;
    node.passedFilter = evaluation.passedFilter;
    node.wkl = evaluation.rankedScore();
    node.expectedReturn = evaluation.expectedReturn;
    node.detail = scoreName(evaluation) + QLatin1Char(' ') + formatWkl(node.wkl);
    if (!evaluation.passedFilter)
        node.detail += QObject::tr(" · filtered out");
}

int SearchTree::childWithKey(int node, const logic::CanonicalKey& key) const
{
    for (int child : m_nodes[static_cast<size_t>(node)].children)
        if (m_nodes[static_cast<size_t>(child)].key == key)
            return child;
    return -1;
}

int SearchTree::newestWithKey(const logic::CanonicalKey& key) const
{
    for (int k = static_cast<int>(m_nodes.size()) - 1; k >= 0; --k)
        if (m_nodes[static_cast<size_t>(k)].key == key)
            return k;
    return -1;
}

void SearchTree::markPathTo(int node, int ancestor)
{
    // Only a path that really leads down from the ancestor is a move.
    int walk = node;
    while (walk >= 0 && walk != ancestor)
        walk = m_nodes[static_cast<size_t>(walk)].parent;
    if (walk != ancestor || ancestor < 0)
        return;
    for (int k = node; k != ancestor; k = m_nodes[static_cast<size_t>(k)].parent)
        m_nodes[static_cast<size_t>(k)].chosen = true;
}

int SearchTree::findParent(const search::StepRecord& step, const logic::CanonicalKey& key)
{
    if (m_nodes.empty())
        return -1;
    switch (step.kind) {
    case search::StepKind::Expansion:
        if (m_lastParent >= 0 && m_nodes[static_cast<size_t>(m_lastParent)].key == key)
            return m_lastParent;
        break;
    case search::StepKind::Neighbourhood:
        if (m_lastParent >= 0) {
            if (const int child = childWithKey(m_lastParent, key); child >= 0) {
                markPathTo(child, m_position);
                return child;
            }
        }
        break;
    case search::StepKind::Extension:
        if (m_position >= 0)
            if (const int child = childWithKey(m_position, key); child >= 0)
                return child;
        break;
    }
    if (m_lastParent >= 0 && m_nodes[static_cast<size_t>(m_lastParent)].key == key)
        return m_lastParent;
    return newestWithKey(key);
}

int SearchTree::addStep(const search::StepRecord& step,
                        const std::vector<search::CandidateEvaluation>& candidates,
                        const std::vector<std::string>& names)
{
    const logic::CanonicalKey self = logic::canonicalKey(step.node);
    int parent = findParent(step, self);
    if (parent < 0) {
        search::CandidateEvaluation root;
        root.canonical = logic::canonicalize(step.node);
        root.key = self;
        parent = addNode(self, -1, step.kind, formulaOf(root, names));
    }
    const size_t firstNew = m_nodes[static_cast<size_t>(parent)].children.size();
    for (const auto& candidate : candidates) {
        if (candidate.key == self) {
            setEvaluation(m_nodes[static_cast<size_t>(parent)], candidate);
            continue;
        }
        const int child = addNode(candidate.key, parent, step.kind, formulaOf(candidate, names));
        setEvaluation(m_nodes[static_cast<size_t>(child)], candidate);
    }
    // Each batch reads best first: passed the filter, then by wKL. Earlier batches stay in place.
    auto& children = m_nodes[static_cast<size_t>(parent)].children;
    std::stable_sort(children.begin() + static_cast<std::ptrdiff_t>(firstNew), children.end(),
                     [&](int a, int b) {
                         const auto& x = m_nodes[static_cast<size_t>(a)];
                         const auto& y = m_nodes[static_cast<size_t>(b)];
                         if (x.passedFilter != y.passedFilter)
                             return x.passedFilter;
                         return x.wkl < y.wkl;
                     });
    m_lastParent = parent;
    if (step.kind == search::StepKind::Neighbourhood)
        m_position = parent;
    return parent;
}

bool SearchTree::markMove(const logic::CanonicalKey& from, const logic::CanonicalKey& to)
{
    for (int k = static_cast<int>(m_nodes.size()) - 1; k >= 0; --k) {
        if (m_nodes[static_cast<size_t>(k)].key != from)
            continue;
        for (int child : m_nodes[static_cast<size_t>(k)].children) {
            if (m_nodes[static_cast<size_t>(child)].key == to) {
                markPathTo(child, k);
                return true;
            }
        }
        for (int child : m_nodes[static_cast<size_t>(k)].children) {
            if (const int grandchild = childWithKey(child, to); grandchild >= 0) {
                markPathTo(grandchild, k);
                return true;
            }
        }
    }
    return false;
}

void SearchTree::markBest(const logic::CanonicalKey& key)
{
    for (auto& node : m_nodes)
        node.best = node.key == key;
}

void SearchTree::resetFolding(bool foldUnchosen)
{
    m_foldUnchosen = foldUnchosen;
    for (auto& node : m_nodes) {
        node.collapsed = false;
        node.othersShown = false;
    }
}

void SearchTree::setCollapsed(int node, bool collapsed)
{
    if (node >= 0 && node < static_cast<int>(m_nodes.size()))
        m_nodes[static_cast<size_t>(node)].collapsed = collapsed;
}

void SearchTree::setOthersShown(int node, bool shown)
{
    if (node >= 0 && node < static_cast<int>(m_nodes.size()))
        m_nodes[static_cast<size_t>(node)].othersShown = shown;
}

int SearchTree::visibleCount() const
{
    return static_cast<int>(
        std::count_if(m_nodes.begin(), m_nodes.end(), [](const auto& n) { return n.visible; }));
}

bool SearchTree::folds(const SearchTreeNode& parent, const SearchTreeNode& child) const
{
    // Only leaves fold: a child with children is where an extension went, part of the shape.
    return m_foldUnchosen && !parent.othersShown && !child.chosen && !child.best &&
           child.children.empty() && !(m_keep && m_keep(child));
}

int SearchTree::countBelow(int node) const
{
    int count = 0;
    for (int child : m_nodes[static_cast<size_t>(node)].children)
        count += 1 + countBelow(child);
    return count;
}

void SearchTree::layout(const Metrics& metrics)
{
    // Visibility first, so that hidden formulas do not widen their columns.
    for (auto& node : m_nodes) {
        node.visible = false;
        node.hiddenBelow = 0;
        node.box = QRectF();
    }
    m_folds.clear();
    std::vector<std::vector<int>> shown(m_nodes.size());
    std::vector<int> foldOf(m_nodes.size(), -1);
    std::function<void(int)> reveal = [&](int index) {
        auto& node = m_nodes[static_cast<size_t>(index)];
        node.visible = true;
        if (node.collapsed) {
            node.hiddenBelow = countBelow(index);
            return;
        }
        SearchTreeFold fold;
        fold.parent = index;
        for (int child : node.children)
            if (folds(node, m_nodes[static_cast<size_t>(child)]))
                fold.members.push_back(child);
        if (fold.members.size() < 2) // a fold of one saves no row
            fold.members.clear();
        for (int child : node.children)
            if (std::find(fold.members.begin(), fold.members.end(), child) == fold.members.end())
                shown[static_cast<size_t>(index)].push_back(child);
        if (!fold.members.empty()) {
            for (int member : fold.members) {
                const auto& m = m_nodes[static_cast<size_t>(member)];
                if (m.passedFilter && (!fold.anyPassed || m.wkl < fold.bestScore))
                    fold.bestScore = m.wkl;
                fold.anyPassed = fold.anyPassed || m.passedFilter;
            }
            foldOf[static_cast<size_t>(index)] = static_cast<int>(m_folds.size());
            m_folds.push_back(std::move(fold));
        }
        for (int child : shown[static_cast<size_t>(index)])
            reveal(child);
    };
    for (int root : m_roots)
        reveal(root);

    std::vector<double> columnWidth;
    const auto widen = [&](int depth, double width) {
        if (static_cast<size_t>(depth) >= columnWidth.size())
            columnWidth.resize(static_cast<size_t>(depth) + 1, 0.0);
        auto& w = columnWidth[static_cast<size_t>(depth)];
        w = std::max(w, width);
    };
    for (const auto& node : m_nodes)
        if (node.visible)
            widen(node.depth, node.textWidth + 2.0 * metrics.padding);
    for (const auto& fold : m_folds)
        widen(m_nodes[static_cast<size_t>(fold.parent)].depth + 1, metrics.foldWidth);
    std::vector<double> columnX(columnWidth.size(), 0.0);
    for (size_t d = 1; d < columnX.size(); ++d)
        columnX[d] = columnX[d - 1] + columnWidth[d - 1] + metrics.columnGap;

    // Leaves take the next row; a parent takes its first child's row, the chosen child first.
    const double pitch = metrics.boxHeight + metrics.rowGap;
    double nextTop = 0.0;
    std::function<double(int)> place = [&](int index) -> double {
        auto& node = m_nodes[static_cast<size_t>(index)];
        const auto d = static_cast<size_t>(node.depth);
        std::vector<int> children = shown[static_cast<size_t>(index)];
        std::stable_partition(children.begin(), children.end(),
                              [&](int c) { return m_nodes[static_cast<size_t>(c)].chosen; });
        const int fold = foldOf[static_cast<size_t>(index)];
        const auto placeFold = [&](double foldTop) {
            m_folds[static_cast<size_t>(fold)].box =
                QRectF(columnX[d + 1], foldTop, columnWidth[d + 1], metrics.boxHeight);
            nextTop = std::max(nextTop, foldTop + pitch);
        };
        double top = nextTop;
        for (size_t k = 0; k < children.size(); ++k) {
            const double childTop = place(children[k]);
            if (k > 0)
                continue;
            top = childTop;
            // Right below the first child: in that column only the first child itself is in the
            // rows of its subtree, so the fold stays next to its parent and a straight search
            // takes two rows.
            if (fold >= 0)
                placeFold(childTop + pitch);
        }
        if (children.empty()) {
            if (fold >= 0)
                placeFold(top);
            else
                nextTop += pitch;
        }
        node.box = QRectF(columnX[d], top, columnWidth[d], metrics.boxHeight);
        return top;
    };
    for (size_t r = 0; r < m_roots.size(); ++r) {
        if (r > 0)
            nextTop += metrics.rootGap;
        place(m_roots[r]);
    }
    buildEdges();
}

void SearchTree::buildEdges()
{
    m_bounds = QRectF();
    for (auto& path : m_edges)
        path.clear();
    for (auto& path : m_chosenEdges)
        path.clear();
    m_foldEdges.clear();
    const auto connect = [](QPainterPath& path, const QRectF& from, const QRectF& to) {
        const QPointF a(from.right(), from.center().y());
        const QPointF b(to.left(), to.center().y());
        const double bend = (b.x() - a.x()) * 0.5;
        path.moveTo(a);
        path.cubicTo(a + QPointF(bend, 0), b - QPointF(bend, 0), b);
    };
    for (const auto& node : m_nodes) {
        if (!node.visible)
            continue;
        m_bounds |= node.box;
        if (node.parent >= 0)
            connect((node.chosen ? m_chosenEdges : m_edges)[static_cast<size_t>(node.via)],
                    m_nodes[static_cast<size_t>(node.parent)].box, node.box);
    }
    for (const auto& fold : m_folds) {
        m_bounds |= fold.box;
        connect(m_foldEdges, m_nodes[static_cast<size_t>(fold.parent)].box, fold.box);
    }
}

} // namespace ltlens::widgets
