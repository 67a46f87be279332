// The search tree: steps become parents of their candidates, moves are marked, the best is
// flagged, the tidy layout does not overlap, unchosen candidates fold and subtrees collapse, and
// the view selects on click, follows the newest step readably and shows an overview.
#include "logic/space.h"
#include "search_tree.h"
#include "search_tree_view.h"

#include <QSignalSpy>
#include <QtTest>

using namespace ltlens;
using widgets::SearchTree;

namespace {

const std::vector<std::string> kNames{"a", "b", "c"};
const logic::SpaceOptions kOptions{3, true, false};

search::CandidateEvaluation evaluationOf(const logic::Explanation& e, double wkl)
{
    search::CandidateEvaluation r;
    r.canonical = logic::canonicalize(e);
    r.key = logic::canonicalKey(r.canonical);
    r.wkl = wkl;
    r.utility = -wkl;
    r.passedFilter = true;
    return r;
}

struct Step {
    search::StepRecord record;
    std::vector<search::CandidateEvaluation> candidates;
};

// A neighbourhood step at `node`: every neighbour evaluated, wKL by position.
Step neighbourhoodStep(int iteration, const logic::Explanation& node)
{
    Step s;
    s.record.iteration = iteration;
    s.record.kind = search::StepKind::Neighbourhood;
    s.record.node = node;
    s.candidates.push_back(evaluationOf(node, 1.0));
    double wkl = 0.5;
    for (const auto& n : logic::neighbourhood(node, kOptions)) {
        s.record.candidates.push_back(logic::canonicalKey(n));
        s.candidates.push_back(evaluationOf(n, wkl));
        wkl *= 0.9;
    }
    return s;
}

void checkNoOverlap(const widgets::SearchTree& tree)
{
    std::vector<QRectF> boxes;
    for (const auto& node : tree.nodes())
        if (node.visible)
            boxes.push_back(node.box);
        else
            QVERIFY(node.box.isNull());
    for (const auto& fold : tree.folds())
        boxes.push_back(fold.box);
    for (size_t i = 0; i < boxes.size(); ++i) {
        QVERIFY(tree.bounds().contains(boxes[i]));
        for (size_t j = i + 1; j < boxes.size(); ++j)
            QVERIFY2(!boxes[i].intersects(boxes[j]), "two boxes overlap");
    }
}

// A search that walks `steps` neighbourhood steps, each time to the last neighbour of the node.
std::vector<Step> walk(const logic::Explanation& root, int steps)
{
    std::vector<Step> out;
    logic::Explanation node = root;
    for (int k = 0; k < steps; ++k) {
        out.push_back(neighbourhoodStep(k + 1, node));
        node = logic::neighbourhood(node, kOptions).back();
    }
    return out;
}

int visibleChildren(const widgets::SearchTree& tree, int node)
{
    int count = 0;
    for (int child : tree.nodes()[static_cast<size_t>(node)].children)
        count += tree.nodes()[static_cast<size_t>(child)].visible ? 1 : 0;
    return count;
}

} // namespace

class TestSearchTree : public QObject {
    Q_OBJECT
private slots:
    void stepsGrowTheTreeAndMarkTheMove()
    {
        const logic::ExplanationSpace space(kOptions, kNames);
        const auto root = space.classes()[5].canonical;
        widgets::SearchTree tree(0);
        const Step first = neighbourhoodStep(1, root);
        const int parent = tree.addStep(first.record, first.candidates, kNames);
        QCOMPARE(parent, 0);
        QCOMPARE(tree.roots().size(), size_t(1));
        QCOMPARE(tree.nodes().size(), first.record.candidates.size() + 1);
        QCOMPARE(tree.nodes()[0].children.size(), first.record.candidates.size());
        QVERIFY(tree.nodes()[0].evaluated); // the node's own evaluation colours the parent
        for (int child : tree.nodes()[0].children) {
            QCOMPARE(tree.nodes()[static_cast<size_t>(child)].depth, 1);
            QVERIFY(tree.nodes()[static_cast<size_t>(child)].evaluated);
            QVERIFY(!tree.nodes()[static_cast<size_t>(child)].chosen);
        }

        // The search moves to the best neighbour and evaluates around it.
        const auto next = logic::neighbourhood(root, kOptions).back();
        const Step second = neighbourhoodStep(2, next);
        const int moved = tree.addStep(second.record, second.candidates, kNames);
        QCOMPARE(tree.nodes()[static_cast<size_t>(moved)].parent, 0);
        QCOMPARE(tree.nodes()[static_cast<size_t>(moved)].key, logic::canonicalKey(next));
        QVERIFY(tree.nodes()[static_cast<size_t>(moved)].chosen);
        QCOMPARE(tree.nodes()[static_cast<size_t>(moved)].children.size(),
                 second.record.candidates.size());

        // An expansion step adds to the node it expands, marked as such.
        Step expansion;
        expansion.record.iteration = 2;
        expansion.record.kind = search::StepKind::Expansion;
        expansion.record.node = next;
        const auto extra = space.classes()[60].canonical;
        expansion.record.candidates.push_back(logic::canonicalKey(extra));
        expansion.candidates.push_back(evaluationOf(extra, 0.01));
        QCOMPARE(tree.addStep(expansion.record, expansion.candidates, kNames), moved);
        const auto& last = tree.nodes().back();
        QCOMPARE(last.via, search::StepKind::Expansion);
        QCOMPARE(last.parent, moved);

        tree.markBest(logic::canonicalKey(extra));
        int flagged = 0;
        for (const auto& n : tree.nodes())
            flagged += n.best ? 1 : 0;
        QCOMPARE(flagged, 1);
        QVERIFY(tree.nodes().back().best);

        tree.layout(widgets::SearchTree::Metrics{});
        checkNoOverlap(tree);
        // Depth is the column: children sit to the right of their parent.
        for (const auto& n : tree.nodes())
            if (n.parent >= 0)
                QVERIFY(n.box.left() > tree.nodes()[static_cast<size_t>(n.parent)].box.right());
        QVERIFY(!tree.edges(search::StepKind::Neighbourhood, true).isEmpty());
        QVERIFY(!tree.edges(search::StepKind::Expansion, false).isEmpty());
    }

    void unchosenCandidatesFoldAndSubtreesCollapse()
    {
        const logic::ExplanationSpace space(kOptions, kNames);
        widgets::SearchTree tree(0);
        for (const Step& s : walk(space.classes()[5].canonical, 2))
            tree.addStep(s.record, s.candidates, kNames);
        const int root = tree.roots().front();
        const size_t rootChildren = tree.nodes()[static_cast<size_t>(root)].children.size();
        int moved = -1;
        for (int child : tree.nodes()[static_cast<size_t>(root)].children)
            if (tree.nodes()[static_cast<size_t>(child)].chosen)
                moved = child;
        QVERIFY(moved >= 0);
        const size_t movedChildren = tree.nodes()[static_cast<size_t>(moved)].children.size();
        QVERIFY(rootChildren > 3 && movedChildren > 3);
        const widgets::SearchTree::Metrics metrics;

        // Unfolded (the model's default), every node has a box.
        tree.layout(metrics);
        QCOMPARE(tree.visibleCount(), static_cast<int>(tree.nodes().size()));
        QVERIFY(tree.folds().empty());
        checkNoOverlap(tree);

        // Folded: the root and the move stay, each step's other leaves are one fold.
        tree.resetFolding(true);
        tree.layout(metrics);
        QCOMPARE(tree.visibleCount(), 2);
        QCOMPARE(tree.folds().size(), size_t(2));
        QCOMPARE(tree.folds()[0].members.size(), rootChildren - 1);
        QCOMPARE(tree.folds()[1].members.size(), movedChildren);
        QVERIFY(tree.folds()[0].anyPassed);
        double best = 1e300;
        for (int m : tree.folds()[0].members)
            best = std::min(best, tree.nodes()[static_cast<size_t>(m)].wkl);
        QCOMPARE(tree.folds()[0].bestScore, best);
        checkNoOverlap(tree);
        const double foldedHeight = tree.bounds().height();

        // The best and kept classes stay out of folds, wherever they occur.
        const auto kept = tree.nodes()[static_cast<size_t>(tree.folds()[1].members.front())].key;
        const auto bestKey = tree.nodes()[static_cast<size_t>(tree.folds()[0].members.front())].key;
        tree.setKeepVisible([&](const widgets::SearchTreeNode& n) { return n.key == kept; });
        tree.markBest(bestKey);
        tree.layout(metrics);
        QVERIFY(tree.visibleCount() >= 4);
        for (const auto& n : tree.nodes())
            if (n.key == kept || n.key == bestKey)
                QVERIFY(n.visible);
        QVERIFY(visibleChildren(tree, root) >= 2);
        QVERIFY(visibleChildren(tree, moved) >= 1);
        checkNoOverlap(tree);
        tree.setKeepVisible({});
        tree.markBest({});

        // One step's others shown: that neighbourhood is back, the other stays folded.
        tree.setOthersShown(root, true);
        tree.layout(metrics);
        QCOMPARE(visibleChildren(tree, root), static_cast<int>(rootChildren));
        QCOMPARE(tree.folds().size(), size_t(1));
        QCOMPARE(tree.folds()[0].parent, moved);
        checkNoOverlap(tree);
        QVERIFY(tree.bounds().height() > foldedHeight);

        // Collapsing the root hides everything below it and counts it.
        tree.setCollapsed(root, true);
        tree.layout(metrics);
        QCOMPARE(tree.visibleCount(), 1);
        QCOMPARE(tree.nodes()[static_cast<size_t>(root)].hiddenBelow,
                 static_cast<int>(tree.nodes().size()) - 1);
        QVERIFY(tree.folds().empty());
        QVERIFY(tree.edges(search::StepKind::Neighbourhood, true).isEmpty());
        tree.setCollapsed(root, false);
        tree.resetFolding(false);
        tree.layout(metrics);
        QCOMPARE(tree.visibleCount(), static_cast<int>(tree.nodes().size()));
    }

    void viewFoldsFollowsAndShowsAnOverview()
    {
        const logic::ExplanationSpace space(kOptions, kNames);
        widgets::SearchTreeView view;
        view.resize(560, 320);
        view.show();
        view.setNames(kNames);
        QVERIFY(view.foldUnchosen() && view.followNewest());
        const auto steps = walk(space.classes()[7].canonical, 9);
        for (const Step& s : steps)
            view.addStep(0, s.record, s.candidates);
        QCoreApplication::processEvents();
        const SearchTree* tree = view.tree(0);
        QCOMPARE(tree->visibleCount(), static_cast<int>(steps.size()));
        QCOMPARE(tree->folds().size(), steps.size());

        // Following: the newest step's node is in view, its label at least 9 pt.
        const QRectF visible = QRectF(view.rect()).adjusted(0, 0, -170, 0);
        const auto newest = view.nodeRect(0, tree->newestParent());
        QVERIFY(newest && visible.intersects(*newest));
        QVERIFY(view.formulaPixels() * 72.0 / view.logicalDpiY() >= 9.0 - 1e-9);
        QVERIFY(!view.nodeRect(0, tree->roots().front())->intersects(visible));

        // The overview holds every shown node, inside its frame.
        const auto frame = view.overviewRect();
        QVERIFY(frame.has_value());
        for (int k = 0; k < static_cast<int>(tree->nodes().size()); ++k) {
            const auto r = view.overviewNodeRect(0, k);
            QCOMPARE(r.has_value(), tree->nodes()[static_cast<size_t>(k)].visible);
            if (r)
                QVERIFY(frame->adjusted(-0.5, -0.5, 0.5, 0.5).contains(*r));
        }
        // A click there centres the view on that point: the root comes into view, and the
        // view no longer follows.
        const QPointF rootInOverview = view.overviewNodeRect(0, tree->roots().front())->center();
        QTest::mouseClick(&view, Qt::LeftButton, {}, rootInOverview.toPoint());
        QVERIFY(view.nodeRect(0, tree->roots().front())->intersects(visible));
        view.addStep(0, steps.back().record, steps.back().candidates);
        QVERIFY(view.nodeRect(0, tree->roots().front())->intersects(visible));

        // A click on a fold shows its candidates.
        int shownFold = -1;
        for (int k = 0; k < static_cast<int>(tree->folds().size()); ++k)
            if (view.foldRect(0, k)->intersects(visible))
                shownFold = k;
        QVERIFY(shownFold >= 0);
        const int parentOfFold = tree->folds()[static_cast<size_t>(shownFold)].parent;
        const size_t members = tree->folds()[static_cast<size_t>(shownFold)].members.size();
        const auto fold = view.foldRect(0, shownFold);
        QSignalSpy selected(&view, &widgets::SearchTreeView::nodeSelected);
        QTest::mouseClick(&view, Qt::LeftButton, {}, fold->intersected(visible).center().toPoint());
        QCOMPARE(selected.count(), 0);
        QCOMPARE(visibleChildren(*tree, parentOfFold), static_cast<int>(members) + 1);

        // Selecting a folded class elsewhere unfolds it; collapsing hides a subtree.
        const auto& lastFold = tree->folds().back();
        const int hidden = lastFold.members.front();
        view.select(tree->nodes()[static_cast<size_t>(hidden)].key);
        QVERIFY(view.nodeRect(0, hidden).has_value());
        view.setCollapsed(0, tree->roots().front(), true);
        QCOMPARE(tree->visibleCount(), 1);
        view.setCollapsed(0, tree->roots().front(), false);

        // The fold switch unfolds everything; following again resets the view.
        view.setFoldUnchosen(false);
        QCOMPARE(tree->visibleCount(), static_cast<int>(tree->nodes().size()));
        QVERIFY(tree->folds().empty());
        view.setFollowNewest(true);
        QCoreApplication::processEvents();
        QVERIFY(view.nodeRect(0, tree->newestParent())->intersects(visible));
    }

    void viewStacksStartsAndSelectsOnClick()
    {
        const logic::ExplanationSpace space(kOptions, kNames);
        widgets::SearchTreeView view;
        view.resize(900, 700);
        view.show();
        view.setNames(kNames);
        for (int start = 0; start < 2; ++start) {
            const Step s = neighbourhoodStep(
                1, space.classes()[static_cast<size_t>(3 + 20 * start)].canonical);
            view.addStep(start, s.record, s.candidates);
        }
        QCOMPARE(view.starts(), (std::vector<int>{0, 1}));
        const int total = view.nodeCount();
        QCOMPARE(total,
                 static_cast<int>(view.tree(0)->nodes().size() + view.tree(1)->nodes().size()));
        view.setBest(1, view.tree(1)->nodes()[1].key);
        QVERIFY(view.tree(1)->nodes()[1].best);

        QSignalSpy selected(&view, &widgets::SearchTreeView::nodeSelected);
        view.setCurrentStart(1);
        QCoreApplication::processEvents();
        QVERIFY(!view.nodeRect(0, 0).has_value()); // start 0 is hidden
        const auto rect = view.nodeRect(1, 0);
        QVERIFY(rect.has_value());
        QTest::mouseClick(&view, Qt::LeftButton, {}, rect->center().toPoint());
        QCOMPARE(selected.count(), 1);
        QCOMPARE(selected.front().front().value<logic::CanonicalKey>(),
                 view.tree(1)->nodes()[0].key);

        // select() highlights every node of the class without emitting.
        view.select(view.tree(1)->nodes()[0].key);
        QCOMPARE(selected.count(), 1);
        QVERIFY(view.isHighlighted(1, 0));
        view.clear();
        QCOMPARE(view.nodeCount(), 0);
    }
};

QTEST_MAIN(TestSearchTree)
#include "tst_search_tree.moc"
