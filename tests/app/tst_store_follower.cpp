// The explorer's view of a run another process is still writing: the follower reads the store
// again when the run has moved on, stops when it ends, and the window shows what it read.
#include "experiment/experiment.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "logic/space.h"
#include "main_window.h"
#include "store/run_store.h"
#include "store_follower.h"

#include <QSignalSpy>
#include <QStatusBar>
#include <QTemporaryDir>
#include <QtTest>

using namespace ltlens;

namespace {

const std::string kCtf = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";

search::CandidateEvaluation evaluation(const Experiment& ex, const char* spec, double wkl)
{
    search::CandidateEvaluation e;
    e.canonical = logic::canonicalize(logic::parseExplanation(spec, ex.predicates));
    e.key = logic::canonicalKey(e.canonical);
    e.spec = logic::toReference(e.canonical, ex.predicates.names());
    e.wkl = wkl;
    e.utility = -wkl;
    e.expectedReturn = 0.9;
    e.passedFilter = true;
    e.learner = "soft-vi";
    return e;
}

struct Writer {
    Experiment ex = loadExperiment(kCtf);
    store::EvaluationContext context = store::evaluationContext(ex);
    std::shared_ptr<store::RunStore> st;
    std::int64_t run = 0;

    explicit Writer(const QString& file)
        : st(std::make_shared<store::RunStore>(file.toStdString()))
    {
        const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
        run = st->beginRun(store::newRunResult("exhaustive", ex, std::nullopt, "a test", space, 2),
                           context, "follow")
                  .id;
    }
    void add(const char* spec, double wkl)
    {
        st->addEvaluation(run, context, evaluation(ex, spec, wkl), ex.predicates.names());
    }
};

} // namespace

class TstStoreFollower : public QObject {
    Q_OBJECT
private slots:
    void followsARunUntilItEnds()
    {
        QTemporaryDir dir;
        Writer writer(dir.filePath("s.db"));
        writer.add("F(psi_ba_rf) & G(!psi_ba_ra)", 0.5);
        // The view's own connection, as the explorer opens it.
        auto view = std::make_shared<store::RunStore>(dir.filePath("s.db").toStdString());
        gui::StoreFollower follower(nullptr, 50);
        QSignalSpy changed(&follower, &gui::StoreFollower::changed);
        QSignalSpy ended(&follower, &gui::StoreFollower::ended);
        QVERIFY(follower.follow(view, writer.run));
        follower.poll();
        QCOMPARE(changed.count(), 0); // nothing new yet

        writer.add("F(psi_ba_rf) & G(!psi_ba_bt)", 0.25);
        QTRY_COMPARE(changed.count(), 1);
        QCOMPARE(changed.last().at(0).value<store::RunResult>().evaluations.size(), size_t(2));
        QVERIFY(follower.following());

        writer.st->finishRun(writer.run, store::RunStatus::Finished, 1.0);
        QTRY_COMPARE(ended.count(), 1);
        QCOMPARE(ended.last().at(0).toString(), QString("finished"));
        QCOMPARE(changed.count(), 2);
        QVERIFY(!follower.following());
        // A finished run is not followed.
        QVERIFY(!follower.follow(view, writer.run));
    }

    void theWindowShowsWhatTheRunHasSoFar()
    {
        QTemporaryDir dir;
        Writer writer(dir.filePath("s.db"));
        writer.add("F(psi_ba_rf) & G(!psi_ba_ra)", 0.5);
        gui::MainWindow window;
        QVERIFY(window.openStore(dir.filePath("s.db"), false));
        QVERIFY(window.showStoredRun(writer.run, false));
        QVERIFY(window.follower()->following());
        QSignalSpy changed(window.follower(), &gui::StoreFollower::changed);
        writer.add("F(psi_ba_rf) & G(!psi_ba_bt)", 0.25);
        window.follower()->poll();
        QCOMPARE(changed.count(), 1);
        QVERIFY2(window.statusBar()->currentMessage().startsWith("Following run 1: 2 candidates"),
                 qPrintable(window.statusBar()->currentMessage()));
        writer.st->finishRun(writer.run, store::RunStatus::Stopped, 1.0);
        window.follower()->poll();
        QCOMPARE(window.statusBar()->currentMessage(),
                 QString("The followed run has ended (stopped)"));
    }
};

QTEST_MAIN(TstStoreFollower)
#include "tst_store_follower.moc"
