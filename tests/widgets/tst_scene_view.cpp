// The scene view's caption: wrapped to the widget's width so a long one (parking's state line)
// is read whole, never taking more than half the widget, and in full in the tooltip.
#include "scene_view.h"

#include <QtTest>

using ltlens::env::Scene;
using ltlens::widgets::SceneView;

namespace {

Scene sceneWithCaption(std::string caption)
{
    Scene s;
    s.width = 70;
    s.height = 42;
    s.caption = std::move(caption);
    return s;
}

// As long as the caption the parking environment writes for one sampled state.
const std::string kLong = "ego (-1.2, -16.9) -14.0 m/s; d_ego_goal 34.49, d_ego_other 18.72, "
                          "d_ego_wall 3.61; other (12.0, 0.4) 2.1 m/s";

} // namespace

class TestSceneView : public QObject {
    Q_OBJECT
private slots:
    void aLongCaptionWrapsInsteadOfBeingCut()
    {
        SceneView v;
        v.resize(220, 240);
        v.setScene(sceneWithCaption(kLong));
        const QRect caption = v.captionRect();
        const int line = v.fontMetrics().height();
        QVERIFY2(caption.height() > 2 * line, "the caption should take several lines");
        QVERIFY(caption.left() >= 0 && caption.right() < v.width());
        QCOMPARE(caption.bottom(), v.height() - 1);
        // Every wrapped line fits in the rectangle it is drawn in.
        const QRect needed = v.fontMetrics().boundingRect(QRect(0, 0, caption.width(), 100000),
                                                          Qt::AlignCenter | Qt::TextWordWrap,
                                                          QString::fromStdString(kLong));
        QVERIFY(needed.width() <= caption.width());
        QVERIFY(needed.height() <= caption.height());
    }

    void aShortCaptionTakesOneLine()
    {
        SceneView v;
        v.resize(320, 320);
        v.setScene(sceneWithCaption("step 3"));
        QCOMPARE(v.captionRect().height(), v.fontMetrics().height() + 6);
    }

    void theDrawingKeepsAtLeastHalfTheWidget()
    {
        SceneView v;
        v.resize(110, 110);
        v.setScene(sceneWithCaption(kLong + "; " + kLong + "; " + kLong));
        QVERIFY(v.captionRect().height() <= v.height() / 2);
    }

    void theTooltipHoldsTheWholeCaption()
    {
        SceneView v;
        v.setScene(sceneWithCaption(kLong));
        QCOMPARE(v.toolTip(), QString::fromStdString(kLong));
        v.clear();
        QVERIFY(v.toolTip().isEmpty());
    }

    void paintingALongCaptionDrawsIt()
    {
        SceneView v;
        v.resize(220, 240);
        v.setScene(sceneWithCaption(kLong));
        const QRect caption = v.captionRect();
        const QImage with = v.grab().toImage();
        v.setScene(sceneWithCaption(""));
        const QImage without = v.grab().toImage();
        // The scene has no shapes, so only the caption can tell the two pictures apart.
        QVERIFY(with.copy(caption) != without.copy(caption));
    }
};

QTEST_MAIN(TestSceneView)
#include "tst_scene_view.moc"
