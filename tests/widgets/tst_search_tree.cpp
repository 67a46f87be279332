// The search tree: steps become parents of their candidates, moves are marked, the best is
// flagged, the tidy layout does not overlap, and the view selects on click.
#include "logic/space.h"
#include "search_tree.h"
#include "search_tree_view.h"

#include <QSignalSpy>
#include <QtTest>

using namespace ltlens;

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
    const auto& nodes = tree.nodes();
    for (size_t i = 0; i < nodes.size(); ++i) {
        QVERIFY(tree.bounds().contains(nodes[i].box));
        for (size_t j = i + 1; j < nodes.size(); ++j)
            QVERIFY2(!nodes[i].box.intersects(nodes[j].box), "two boxes overlap");
    }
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
