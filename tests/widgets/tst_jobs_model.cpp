// The jobs table: states, matching of search jobs, trimming, cancel buttons, convergence curve.
#include "jobs_model.h"
#include "jobs_panel.h"

#include <QPushButton>
#include <QSignalSpy>
#include <QTableView>
#include <QtTest>
#include <qcustomplot.h>

using namespace ltlens;
using widgets::JobsModel;
using S = JobsModel::State;

namespace {

search::CandidateEvaluation evaluation(const std::string& spec, double seconds, int sweeps)
{
    search::CandidateEvaluation e;
    e.spec = spec;
    e.seconds = seconds;
    e.sweeps = sweeps;
    for (int k = 0; k < sweeps; ++k)
        e.residuals.push_back(static_cast<float>(std::pow(0.5, k)));
    return e;
}

QString cell(const JobsModel& m, int row, int column)
{
    return m.data(m.index(row, column), Qt::DisplayRole).toString();
}

} // namespace

class TestJobsModel : public QObject {
    Q_OBJECT
private slots:
    void onDemandLifecycle()
    {
        JobsModel m;
        m.addQueued(7, "F(a) & G(b)");
        QCOMPARE(m.rowCount(), 1);
        QCOMPARE(m.at(0)->state, S::Queued);
        QVERIFY(m.data(m.index(0, 0), JobsModel::CancellableRole).toBool());
        QCOMPARE(m.data(m.index(0, 0), JobsModel::ProgressRole).toInt(), 0);
        m.markRunning(7);
        QCOMPARE(m.at(0)->state, S::Running);
        QCOMPARE(m.data(m.index(0, 0), JobsModel::ProgressRole).toInt(), -1);
        m.finished(7, -1, evaluation("F(a) & G(b)", 0.0123, 42), false);
        QCOMPARE(m.at(0)->state, S::Done);
        QCOMPARE(cell(m, 0, JobsModel::Milliseconds), QString("12.3"));
        QCOMPARE(cell(m, 0, JobsModel::Sweeps), QString("42"));
        QVERIFY(!m.data(m.index(0, 0), JobsModel::CancellableRole).toBool());
        // Unknown ids change nothing.
        m.failed(99, "boom");
        m.cancelled(99);
        QCOMPARE(m.at(0)->state, S::Done);
    }

    void failedAndCancelled()
    {
        JobsModel m;
        m.addQueued(1, "F(a) & G(b)");
        m.addQueued(2, "F(b) & G(a)");
        QCOMPARE(m.at(0)->id, 2); // newest first
        m.failed(1, "forward failed (NaN)");
        m.cancelled(2);
        QCOMPARE(m.at(1)->state, S::Failed);
        QCOMPARE(m.data(m.index(1, 0), Qt::ToolTipRole).toString(),
                 QString("forward failed (NaN)"));
        QCOMPARE(m.at(0)->state, S::Cancelled);
        QCOMPARE(m.count(S::Failed), 1);
        QCOMPARE(m.count(S::Cancelled), 1);
    }

    void searchJobsMatchByStartAndSpec()
    {
        JobsModel m;
        m.searchStarted(0, "F(a) & G(b)");
        m.searchStarted(1, "F(a) & G(b)");
        m.finished(-1, 1, evaluation("F(a) & G(b)", 0.02, 10), false);
        QCOMPARE(m.at(0)->state, S::Done); // start 1's row
        QCOMPARE(m.at(0)->start, 1);
        QCOMPARE(m.at(1)->state, S::Running);
        QVERIFY(!m.data(m.index(1, 0), JobsModel::CancellableRole).toBool());
        // A cache hit never started a job: it is listed as cached.
        m.finished(-1, 0, evaluation("F(c) & G(d)", 0.0, 0), true);
        QCOMPARE(m.rowCount(), 3);
        QCOMPARE(m.at(0)->state, S::Cached);
        // The run ends: what still runs is cancelled, on-demand jobs are left alone.
        m.addQueued(5, "F(x) & G(y)");
        m.cancelUnfinished();
        QCOMPARE(m.count(S::Running), 0);
        QCOMPARE(m.count(S::Cancelled), 1);
        QCOMPARE(m.count(S::Queued), 1);
    }

    // A run failed in the user's code: the job the message names fails with the traceback as its
    // tooltip; the others are left to be cancelled when the run ends.
    void aFailedRunFailsTheJobItNames()
    {
        JobsModel m;
        m.searchStarted(0, "F(a) & G(b)");
        m.searchStarted(1, "F(b) & G(a)");
        const QString message = "walk.py: environment walk failed on candidate F(b) & G(a): "
                                "walk.Walk.step raised ValueError: broke\n\nTraceback ...";
        m.failUnfinished(message);
        QCOMPARE(m.at(0)->state, S::Failed);
        QCOMPARE(m.data(m.index(0, 0), Qt::ToolTipRole).toString(), message);
        QCOMPARE(m.at(1)->state, S::Running);
        // A message that names no running job fails them all.
        m.failUnfinished("the Python host exited");
        QCOMPARE(m.at(1)->state, S::Failed);
        QCOMPARE(m.count(S::Failed), 2);
        // Nothing unfinished: the failure is a row of its own.
        m.failUnfinished("walk.Walk.reset raised KeyError\n\nTraceback ...");
        QCOMPARE(m.rowCount(), 3);
        QCOMPARE(m.at(0)->state, S::Failed);
        QCOMPARE(m.at(0)->spec, QString("walk.Walk.reset raised KeyError"));
    }

    void oldFinishedRowsAreDropped()
    {
        JobsModel m;
        m.setMaxFinishedRows(3);
        m.addQueued(1, "first"); // stays queued: never dropped
        for (int k = 0; k < 5; ++k) {
            const std::string spec = "s" + std::to_string(k);
            m.searchStarted(0, QString::fromStdString(spec));
            m.finished(-1, 0, evaluation(spec, 0.01, 3), false);
        }
        QCOMPARE(m.rowCount(), 6); // the oldest is unfinished, so nothing could go
        m.finished(1, -1, evaluation("first", 0.01, 3), false);
        m.searchStarted(0, "s5");
        QCOMPARE(m.rowCount(), 3);
        QCOMPARE(cell(m, 0, JobsModel::Candidate), QString("s5"));
        QCOMPARE(cell(m, 2, JobsModel::Candidate), QString("s3"));
        // Ids of dropped jobs no longer resolve.
        m.markRunning(1);
        QCOMPARE(m.count(S::Running), 1);
    }

    void panelCancelsOnlyOnDemandJobs()
    {
        widgets::JobsPanel panel;
        auto* m = panel.model();
        m->searchStarted(0, "F(a) & G(b)");
        m->addQueued(3, "F(b) & G(a)");
        QSignalSpy cancelOne(&panel, &widgets::JobsPanel::cancelJobRequested);
        QSignalSpy cancelAll(&panel, &widgets::JobsPanel::cancelAllRequested);
        QPushButton* one = nullptr;
        QPushButton* all = nullptr;
        for (auto* b : panel.findChildren<QPushButton*>())
            (b->text().contains("selected") ? one : all) = b;
        QVERIFY(one && all);
        QVERIFY(all->isEnabled());
        panel.table()->setCurrentIndex(m->index(1, 0)); // the search job
        QVERIFY(!one->isEnabled());
        panel.table()->setCurrentIndex(m->index(0, 0)); // the on-demand job
        QVERIFY(one->isEnabled());
        one->click();
        QCOMPARE(cancelOne.count(), 1);
        QCOMPARE(cancelOne.front().front().toInt(), 3);
        all->click();
        QCOMPARE(cancelAll.count(), 1);
    }

    void panelPlotsTheConvergenceCurve()
    {
        widgets::JobsPanel panel;
        auto* m = panel.model();
        m->addQueued(1, "F(a) & G(b)");
        QVERIFY(!panel.showCurveOf(0)); // nothing reported yet
        m->finished(1, -1, evaluation("F(a) & G(b)", 0.01, 12), false);
        panel.table()->setCurrentIndex(m->index(0, 0));
        QCOMPARE(panel.curvePlot()->graph(0)->dataCount(), 12);
        QVERIFY(panel.showCurveOf(0));
        QVERIFY(!panel.showCurveOf(5));
        QCOMPARE(panel.curvePlot()->graph(0)->dataCount(), 0);

        // An RL candidate: its learning curve, mean return against steps, on a linear axis.
        auto rl = evaluation("F(c) & G(d)", 2.0, 0);
        rl.learner = "ppo";
        for (int k = 1; k <= 5; ++k) {
            rl.curveSteps.push_back(4096.0f * k);
            rl.curveReturns.push_back(0.1f * k);
        }
        m->addQueued(2, "F(c) & G(d)");
        m->finished(2, -1, rl, false);
        QVERIFY(panel.showCurveOf(0)); // newest first
        QCOMPARE(panel.curvePlot()->graph(0)->dataCount(), 5);
        QCOMPARE(panel.curvePlot()->yAxis->label(), QString("mean episode return"));
        QVERIFY(panel.curvePlot()->yAxis->scaleType() == QCPAxis::stLinear);
        QVERIFY(panel.showCurveOf(1)); // back to the residual, log scale
        QCOMPARE(panel.curvePlot()->yAxis->label(), QString("Bellman residual"));
        QVERIFY(panel.curvePlot()->yAxis->scaleType() == QCPAxis::stLogarithmic);
    }

    // A running RL training: its row shows steps, return, entropy and an ETA while it runs, its
    // bar the fraction of steps, and the selected row's plot the curve so far, growing.
    void runningTrainingsShowTheirProgress()
    {
        widgets::JobsPanel panel;
        auto* m = panel.model();
        QVERIFY(panel.table()->isColumnHidden(JobsModel::Training)); // until a training reports
        m->searchStarted(0, "F(a) & G(b)");
        QCOMPARE(m->data(m->index(0, 0), JobsModel::ProgressRole).toInt(), -1); // busy
        learn::TrainProgress p;
        p.totalSteps = 2'000'000;
        p.episodes = 10;
        p.entropy = 0.812;
        p.steps = 400'000;
        p.meanEpisodeReturn = -3.25;
        m->trainingProgress(0, "F(a) & G(b)", p);
        QCOMPARE(m->rowCount(), 1);
        QVERIFY(!panel.table()->isColumnHidden(JobsModel::Training));
        QCOMPARE(m->data(m->index(0, 0), JobsModel::ProgressRole).toInt(), 20);
        QCOMPARE(cell(*m, 0, JobsModel::Training),
                 QString("400k / 2M steps · return -3.25 · entropy 0.812"));
        QVERIFY(std::isnan(JobsModel::trainingSecondsLeft(*m->at(0)))); // one point: no rate
        // Nothing selected: the plot follows the training that reported.
        QCOMPARE(panel.curvePlot()->graph(0)->dataCount(), 1);
        panel.table()->setCurrentIndex(m->index(0, 0));
        QCOMPARE(panel.curvePlot()->graph(0)->dataCount(), 1);
        QCOMPARE(panel.curvePlot()->yAxis->label(), QString("mean episode return"));

        QTest::qWait(120);
        p.steps = 800'000;
        p.meanEpisodeReturn = -1.5;
        m->trainingProgress(0, "F(a) & G(b)", p);
        QCOMPARE(panel.curvePlot()->graph(0)->dataCount(), 2);
        // 400k steps in >= 120 ms, 1.2M to go: at least 360 ms, and far less than a minute here.
        const double left = JobsModel::trainingSecondsLeft(*m->at(0));
        QVERIFY2(left >= 0.35 && left < 60.0, qPrintable(QString::number(left)));
        QVERIFY(cell(*m, 0, JobsModel::Training).contains(" · ETA "));

        // A training no row was opened for (a race's) gets one, matched again when it finishes.
        p.steps = 250'000;
        m->trainingProgress(-1, "F(c) & G(d)", p);
        QCOMPARE(m->rowCount(), 2);
        QCOMPARE(m->count(S::Running), 2);
        m->finished(-1, -1, evaluation("F(c) & G(d)", 1.0, 0), false);
        QCOMPARE(m->count(S::Running), 1);
        QVERIFY(!cell(*m, 0, JobsModel::Training).contains("ETA")); // done: no ETA
        // A second replicate in the same row starts its curve again.
        p.steps = 100'000;
        m->trainingProgress(0, "F(a) & G(b)", p);
        QCOMPARE(int(m->at(1)->liveCurve.size()), 1);
    }
};

QTEST_MAIN(TestJobsModel)
#include "tst_jobs_model.moc"
