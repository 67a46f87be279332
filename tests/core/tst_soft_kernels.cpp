// The vectorised kernels of the exact solvers against the scalar reference: exp, the row-wise
// log-sum-exp and the soft backup, including the rows a vector leaves over and the rows that
// take the shortcut (every entry the maximum, or far below it).
#include "learn/exact_product.h"
#include "learn/soft_kernels.h"

#include <cmath>
#include <random>
#include <vector>

#include <QtTest>

using namespace ltlens::learn;

namespace {

double relativeError(double a, double b)
{
    return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

} // namespace

class TestSoftKernels : public QObject {
    Q_OBJECT
private slots:
    void expIsWithinTwoUlpOfStdExp()
    {
        qInfo("vectorised kernels: %s", vectorisedKernelName());
        std::vector<double> x;
        for (double v = -708.0; v <= 709.0; v += 0.0137)
            x.push_back(v);
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> small(-1.0, 1.0);
        for (int k = 0; k < 20000; ++k)
            x.push_back(small(rng) * std::pow(10.0, -k % 12));
        x.push_back(0.0);
        std::vector<double> fast(x.size()), exact(x.size());
        expArray(x.data(), fast.data(), static_cast<std::ptrdiff_t>(x.size()), Kernels::Vectorised);
        expArray(x.data(), exact.data(), static_cast<std::ptrdiff_t>(x.size()), Kernels::Scalar);
        double worst = 0.0;
        for (size_t k = 0; k < x.size(); ++k) {
            QCOMPARE(exact[k], std::exp(x[k]));
            worst = std::max(worst, relativeError(fast[k], exact[k]));
        }
        qInfo("exp: largest relative error %.3g over %zu arguments", worst, x.size());
        QVERIFY2(worst < 4.5e-16, qPrintable(QString::number(worst)));
        double zero = 0.0, one = 0.0;
        expArray(&zero, &one, 1, Kernels::Vectorised);
        QCOMPARE(one, 1.0); // exactly: the shortcut for maxima relies on it
    }

    void expHandlesEveryTailLengthAndClampsUnderflow()
    {
        for (std::ptrdiff_t n = 1; n <= 9; ++n) {
            std::vector<double> x(static_cast<size_t>(n)), out(static_cast<size_t>(n) + 1, -7.0);
            for (std::ptrdiff_t k = 0; k < n; ++k)
                x[static_cast<size_t>(k)] = -0.5 * static_cast<double>(k);
            expArray(x.data(), out.data(), n, Kernels::Vectorised);
            for (std::ptrdiff_t k = 0; k < n; ++k)
                QVERIFY(relativeError(out[static_cast<size_t>(k)],
                                      std::exp(x[static_cast<size_t>(k)])) < 4.5e-16);
            QCOMPARE(out[static_cast<size_t>(n)], -7.0); // nothing written past the end
        }
        double tiny = -1000.0, out = 0.0;
        expArray(&tiny, &out, 1, Kernels::Vectorised);
        QVERIFY(out > 0.0 && out < 1e-300); // exp(-708), as documented
    }

    void logSumExpMatchesTheScalarPath()
    {
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> q(-1.0, 1.0);
        double worst = 0.0;
        for (int rows : {1, 2, 3, 4, 5, 7, 8, 37, 1000})
            for (int columns : {1, 2, 5, 9})
                for (double tau : {0.003, 0.1, 10.0}) {
                    Eigen::MatrixXd m(rows, columns);
                    for (Eigen::Index k = 0; k < m.size(); ++k)
                        m.data()[k] = q(rng);
                    // Rows for the shortcut: all entries equal; the maximum and far-off values.
                    if (rows > 2) {
                        m.row(0).setConstant(0.25);
                        m.row(1).setConstant(-1.0);
                        m(1, 0) = 0.5;
                    }
                    std::vector<double> fast(static_cast<size_t>(rows) + 1, 42.0),
                        slow(static_cast<size_t>(rows)), scratch(static_cast<size_t>(rows));
                    logSumExpRows(m.data(), rows, columns, tau, fast.data(), scratch.data(),
                                  Kernels::Vectorised);
                    logSumExpRows(m.data(), rows, columns, tau, slow.data(), scratch.data(),
                                  Kernels::Scalar);
                    QCOMPARE(fast[static_cast<size_t>(rows)], 42.0);
                    for (int s = 0; s < rows; ++s) {
                        const double scale = std::abs(slow[static_cast<size_t>(s)]) + tau;
                        const double error =
                            std::abs(fast[static_cast<size_t>(s)] - slow[static_cast<size_t>(s)]) /
                            scale;
                        worst = std::max(worst, error);
                    }
                    if (rows > 2) {
                        const double expected = 0.25 + tau * std::log(static_cast<double>(columns));
                        QVERIFY(std::abs(fast[0] - expected) <= 4e-16 * (0.25 + tau));
                    }
                }
        qInfo("log-sum-exp: largest error %.3g of |lse| + tau", worst);
        QVERIFY2(worst < 1e-15, qPrintable(QString::number(worst)));
    }

    void softBackupAgreesOnBothPaths()
    {
        std::mt19937_64 rng(9);
        std::uniform_real_distribution<double> q(0.0, 1.0);
        Eigen::MatrixXd m(1001, 5);
        for (Eigen::Index k = 0; k < m.size(); ++k)
            m.data()[k] = q(rng);
        Eigen::VectorXd vFast, vSlow;
        Eigen::MatrixXd pFast, pSlow;
        Eigen::ArrayXd lse, scratch;
        softBackup(m, 0.003, vFast, &pFast, lse, scratch, Kernels::Vectorised);
        softBackup(m, 0.003, vSlow, &pSlow, lse, scratch, Kernels::Scalar);
        QVERIFY((vFast - vSlow).cwiseAbs().maxCoeff() < 1e-15);
        // log pi = (Q - lse) / tau: the lse's rounding divided by the temperature.
        QVERIFY((pFast - pSlow).cwiseAbs().maxCoeff() < 1e-12);
        for (Eigen::Index s = 0; s < m.rows(); ++s)
            QVERIFY(std::abs(pFast.row(s).array().exp().sum() - 1.0) < 1e-12);
    }
};

QTEST_APPLESS_MAIN(TestSoftKernels)
#include "tst_soft_kernels.moc"
