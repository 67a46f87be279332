// The lattice: one node per class, grey until evaluated, colour by wKL, selection, find, click,
// exports, and a layout without overlaps.
#include "colormap.h"
#include "lattice_view.h"
#include "logic/space.h"

#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;

namespace {

std::vector<std::string> names(int n)
{
    std::vector<std::string> out;
    for (int k = 0; k < n; ++k)
        out.push_back("p" + std::to_string(k));
    return out;
}

std::shared_ptr<const logic::ExplanationSpace> space(int n)
{
    return std::make_shared<const logic::ExplanationSpace>(logic::SpaceOptions{n, true, false},
                                                           names(n));
}

search::CandidateEvaluation evaluationOf(const logic::ExplanationClass& c, double wkl,
                                         bool passed = true)
{
    search::CandidateEvaluation e;
    e.canonical = c.canonical;
    e.key = c.key;
    e.wkl = wkl;
    e.utility = -wkl;
    e.passedFilter = passed;
    e.expectedReturn = passed ? 0.9 : 0.0;
    return e;
}

} // namespace

class TestLatticeView : public QObject {
    Q_OBJECT
private slots:
    void oneNodePerClass()
    {
        widgets::LatticeView view;
        QCOMPARE(view.nodeCount(), 0);
        view.setSpace(space(4));
        QCOMPARE(view.nodeCount(), 1408);
        view.setSpace(space(3));
        QCOMPARE(view.nodeCount(), 96);
    }

    void layoutHasNoOverlapsAndStaysInBounds()
    {
        widgets::LatticeView view;
        const auto s = space(4);
        view.setSpace(s);
        std::vector<QRectF> rects;
        for (const auto& c : s->classes()) {
            const auto r = view.nodeSceneRect(c.key);
            QVERIFY(r.has_value());
            QVERIFY(view.sceneBounds().contains(*r));
            rects.push_back(*r);
        }
        std::sort(rects.begin(), rects.end(), [](const QRectF& a, const QRectF& b) {
            return a.left() < b.left() || (a.left() == b.left() && a.top() < b.top());
        });
        for (size_t i = 0; i < rects.size(); ++i)
            for (size_t j = i + 1; j < rects.size() && rects[j].left() < rects[i].right(); ++j)
                QVERIFY2(!rects[i].intersects(rects[j]), "two nodes overlap");
    }

    void greyUntilEvaluatedThenColouredByWkl()
    {
        widgets::LatticeView view;
        const auto s = space(3);
        view.setSpace(s);
        const auto& a = s->classes()[0];
        const auto& b = s->classes()[1];
        const auto& c = s->classes()[2];
        const QColor grey = *view.nodeColour(a.key);
        QCOMPARE(*view.nodeColour(b.key), grey);
        view.setEvaluation(evaluationOf(a, 1e-3));
        view.setEvaluation(evaluationOf(b, 1.0));
        QVERIFY(*view.nodeColour(a.key) != grey);
        QVERIFY(*view.nodeColour(b.key) != grey);
        QVERIFY(*view.nodeColour(a.key) != *view.nodeColour(b.key));
        QCOMPARE(*view.nodeColour(c.key), grey);
        // Same wKL, same colour; clearing greys everything again.
        view.setEvaluation(evaluationOf(c, 1e-3));
        QCOMPARE(*view.nodeColour(c.key), *view.nodeColour(a.key));
        view.clearEvaluations();
        QCOMPARE(*view.nodeColour(a.key), grey);
        QVERIFY(!view.nodeColour(logic::CanonicalKey{123456, 654321}).has_value());
    }

    // A candidate with no evaluation states carries a stand-in wKL (999): it takes the darkest
    // colour without widening the automatic range, so real wKLs keep the whole scale.
    void aCandidateWithoutStatesDoesNotStretchTheScale()
    {
        widgets::LatticeView view;
        const auto s = space(3);
        view.setSpace(s);
        const auto& a = s->classes()[0];
        const auto& b = s->classes()[1];
        const auto& c = s->classes()[2];
        view.setEvaluation(evaluationOf(a, 0.5));
        view.setEvaluation(evaluationOf(b, 5.0));
        const QColor best = *view.nodeColour(a.key);
        const QColor worst = *view.nodeColour(b.key);
        auto none = evaluationOf(c, search::kNoStatesWkl);
        none.passedFilter = false;
        view.setEvaluation(none);
        QCOMPARE(*view.nodeColour(a.key), best);
        QCOMPARE(*view.nodeColour(b.key), worst);
        QCOMPARE(*view.nodeColour(c.key), worst);
        QCOMPARE(widgets::formatWkl(search::kNoStatesWkl), QString("no states"));
        QCOMPARE(widgets::formatWkl(0.5), QString("5.00e-01"));
    }

    void selectionFindAndClick()
    {
        widgets::LatticeView view;
        view.resize(900, 600);
        view.show();
        const auto s = space(3);
        view.setSpace(s);
        QSignalSpy selected(&view, &widgets::LatticeView::nodeSelected);
        const auto& target = s->classes()[17];
        view.select(target.key);
        QCOMPARE(selected.count(), 0); // select() never emits
        QCOMPARE(*view.selectedKey(), target.key);
        view.clearSelection();
        QVERIFY(!view.selectedKey());

        QVERIFY(view.find("p2"));
        QCOMPARE(selected.count(), 1);
        QVERIFY(view.selectedKey().has_value());
        QVERIFY(!view.find("no such formula"));
        QCOMPARE(selected.count(), 1);

        // A click on a node selects that node.
        QCoreApplication::processEvents();
        const auto& clicked = s->classes()[40];
        const auto rect = view.nodeRect(clicked.key);
        QVERIFY(rect.has_value());
        QVERIFY(view.rect().contains(rect->center().toPoint()));
        QTest::mouseClick(&view, Qt::LeftButton, {}, rect->center().toPoint());
        QCOMPARE(selected.count(), 2);
        QCOMPARE(selected.last().front().value<logic::CanonicalKey>(), clicked.key);
    }

    void exportsPngAndSvg()
    {
        widgets::LatticeView view;
        view.resize(800, 500);
        const auto s = space(4);
        view.setSpace(s);
        for (size_t k = 0; k < s->classes().size(); k += 7)
            view.setEvaluation(
                evaluationOf(s->classes()[k], 1e-3 * static_cast<double>(k + 1), k % 2 == 0));
        view.setSearchPath(0, {s->classes()[0].key, s->classes()[7].key, s->classes()[14].key});
        QTemporaryDir dir;
        QVERIFY(view.exportImage(dir.filePath("l.png")));
        QImage png(dir.filePath("l.png"));
        QVERIFY(!png.isNull());
        QVERIFY(png.width() >= 800);
        QVERIFY(view.exportImage(dir.filePath("l.svg")));
        QFile svg(dir.filePath("l.svg"));
        QVERIFY(svg.open(QIODevice::ReadOnly));
        QVERIFY(svg.readAll().contains("<svg"));
        QVERIFY(!view.exportImage(dir.filePath("missing/dir/l.png")));
    }
};

QTEST_MAIN(TestLatticeView)
#include "tst_lattice_view.moc"
