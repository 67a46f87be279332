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
    }
};

QTEST_MAIN(TestDistributionView)
#include "tst_distribution_view.moc"
