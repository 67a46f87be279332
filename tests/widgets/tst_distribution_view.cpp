// The distribution view: probability bars for discrete actions, Gaussian densities for
// continuous ones, and the way back.
#include "distribution_view.h"

#include <cmath>

#include <QtTest>
#include <qcustomplot.h>

using ltlens::widgets::DistributionView;

class TestDistributionView : public QObject {
    Q_OBJECT
private slots:
    void gaussiansAndBars()
    {
        DistributionView view;
        view.setDistributions({0.1, 0.2, 0.3, 0.2, 0.2}, {0.2, 0.2, 0.2, 0.2, 0.2}, "bars");
        QVERIFY(!view.showsGaussians());
        QCOMPARE(view.targetValues().size(), size_t(5));

        // (mean..., log-std...) for two dimensions.
        view.setGaussians({0.5, -0.2, std::log(0.3), std::log(0.1)},
                          {0.4, 0.0, std::log(0.5), std::log(0.2)}, {"acceleration", "steering"},
                          "gaussians");
        QVERIFY(view.showsGaussians());
        QCOMPARE(view.plot()->graphCount(), 4);
        QVERIFY(view.targetValues().empty()); // no bars meanwhile
        // The target's first density peaks at its mean with 1 / (sigma sqrt(2 pi)).
        const auto* data = view.plot()->graph(0)->data().data();
        double peak = 0.0, at = 0.0;
        for (auto it = data->constBegin(); it != data->constEnd(); ++it)
            if (it->value > peak) {
                peak = it->value;
                at = it->key;
            }
        QVERIFY(std::abs(at - 0.5) < 0.05);
        QVERIFY(std::abs(peak - 1.0 / (0.3 * std::sqrt(2 * M_PI))) < 0.02);
        QCOMPARE(view.plot()->graph(2)->name(), QString("target steering"));
        QVERIFY(view.plot()->graph(2)->pen().style() == Qt::DashLine);

        // Back to bars; and mismatched sizes draw nothing.
        view.setDistributions({0.5, 0.5}, {0.9, 0.1}, "bars again");
        QVERIFY(!view.showsGaussians());
        QCOMPARE(view.plot()->graphCount(), 0);
        QCOMPARE(view.targetValues(), (std::vector<double>{0.5, 0.5}));
        view.setGaussians({0.1, 0.2, 0.3}, {0.1}, {"a", "b"}, "bad");
        QVERIFY(!view.showsGaussians());
        view.clear();
        QVERIFY(view.targetValues().empty());
        QVERIFY(view.showsBars());

        // Continuous actions with no state chosen: no bars, no curves, a hint; bars come back.
        view.clearGaussians("select a state");
        QVERIFY(!view.showsBars() && !view.showsGaussians());
        QCOMPARE(view.plot()->xAxis->label(), QString("select a state"));
        view.setDistributions({0.5, 0.5}, {0.9, 0.1}, "bars");
        QVERIFY(view.showsBars());
        QCOMPARE(view.targetValues(), (std::vector<double>{0.5, 0.5}));
    }

    // The legend sits over "stay" and "left", never over the bars of down, right and up.
    void theLegendLeavesTheLikelyActionsVisible()
    {
        DistributionView view;
        view.resize(600, 300);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        view.setDistributions({0.0, 0.0, 1.0, 1.0, 1.0}, {0.0, 0.0, 1.0, 1.0, 1.0}, "bars");
        auto* plot = view.plot();
        plot->replot();
        const QRect legend = plot->legend->outerRect();
        QVERIFY(legend.width() > 0 && legend.height() > 0);
        for (double key : {2.0, 3.0, 4.0}) {
            const QRectF bar(
                QPointF(plot->xAxis->coordToPixel(key - 0.4), plot->yAxis->coordToPixel(1.0)),
                QPointF(plot->xAxis->coordToPixel(key + 0.4), plot->yAxis->coordToPixel(0.0)));
            QVERIFY2(!legend.intersects(bar.toRect()),
                     qPrintable(QString("legend over the bar at %1").arg(key)));
        }
    }

    // Gaussians: the legend takes the top corner the curves leave emptier, and the action bars
    // put it back over "stay" and "left".
    void theLegendAvoidsTheGaussians()
    {
        DistributionView view;
        const auto corner = [&] {
            return view.plot()->axisRect()->insetLayout()->insetAlignment(0) &
                   (Qt::AlignLeft | Qt::AlignRight);
        };
        // Both dimensions on the right (mean 2, sigma 0.3): the left corner is free.
        view.setGaussians({2.0, 2.5, std::log(0.3), std::log(0.3)},
                          {2.2, 2.4, std::log(0.3), std::log(0.3)}, {"a", "b"}, "right");
        QCOMPARE(int(corner()), int(Qt::AlignLeft));
        view.setGaussians({-2.0, -2.5, std::log(0.3), std::log(0.3)},
                          {-2.2, -2.4, std::log(0.3), std::log(0.3)}, {"a", "b"}, "left");
        QCOMPARE(int(corner()), int(Qt::AlignRight));
        view.setDistributions({0.0, 0.0, 1.0, 0.0, 0.0}, {0.0, 0.0, 1.0, 0.0, 0.0}, "bars");
        QCOMPARE(int(corner()), int(Qt::AlignLeft));

        // Curves in both corners: they pass below the legend.
        view.resize(500, 260);
        view.show();
        QVERIFY(QTest::qWaitForWindowExposed(&view));
        for (int pass = 0; pass < 2; ++pass) { // the second pass knows the layout of the first
            view.setGaussians({-2.0, 2.0, std::log(0.5), std::log(0.5)},
                              {-2.1, 2.1, std::log(0.5), std::log(0.5)}, {"a", "b"}, "both");
            view.plot()->replot();
        }
        const double peak = 1.0 / (0.5 * std::sqrt(2.0 * M_PI));
        const QRect legend = view.plot()->legend->outerRect();
        QVERIFY(legend.height() > 0);
        QVERIFY2(view.plot()->yAxis->coordToPixel(peak) > legend.bottom(),
                 qPrintable(QString("peak at %1 px, legend bottom %2 px")
                                .arg(view.plot()->yAxis->coordToPixel(peak))
                                .arg(legend.bottom())));
    }

    void theHistogramKeepsEightDecades()
    {
        // Contributions of states where both policies saturate an action can be 1e-250; they go
        // to the first bar instead of stretching the axis.
        ltlens::widgets::StatePlots plots;
        plots.setData({0.25, 0.25, 0.25, 0.25}, {1e-250, 1e-3, 0.5, 2.0});
        auto* bars = qobject_cast<QCPBars*>(plots.contributionsPlot()->plottable(0));
        QVERIFY(bars);
        double lowest = 1e9, count = 0;
        for (auto it = bars->data()->constBegin(); it != bars->data()->constEnd(); ++it) {
            lowest = std::min(lowest, it->key);
            count += it->value;
        }
        QCOMPARE(count, 4.0);
        QVERIFY(lowest > std::log10(2.0) - 8.0 - 0.2);
        QVERIFY(plots.contributionsPlot()->xAxis->label().contains("first bar"));
        plots.setData({0.5, 0.5}, {0.1, 1.0});
        QCOMPARE(plots.contributionsPlot()->xAxis->label(), QString("log10 of w_i KL_i"));
    }
};

QTEST_MAIN(TestDistributionView)
#include "tst_distribution_view.moc"
