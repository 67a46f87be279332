#include "main_window.h"

#include <QLabel>
#include <QTableView>
#include <QTemporaryDir>
#include <QtTest>

class TestMainWindow : public QObject {
    Q_OBJECT
private slots:
    void opensTheBundledExperiment()
    {
        ltlens::gui::MainWindow w;
        QVERIFY(w.openExperiment(LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json", false));
        auto* table = w.findChild<QTableView*>();
        QVERIFY(table);
        QCOMPARE(table->model()->rowCount(), 1408);
        QVERIFY(w.windowTitle().contains("ctf-paper"));
    }

    void badFileKeepsTheSession()
    {
        ltlens::gui::MainWindow w;
        QVERIFY(w.openExperiment(LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json", false));
        QTemporaryDir dir;
        QFile f(dir.filePath("broken.json"));
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("{ not json");
        f.close();
        QVERIFY(!w.openExperiment(f.fileName(), false));
        QVERIFY(w.lastError().contains("invalid JSON"));
        QCOMPARE(w.findChild<QTableView*>()->model()->rowCount(), 1408);
        QVERIFY(w.windowTitle().contains("ctf-paper"));
    }
};

QTEST_MAIN(TestMainWindow)
#include "tst_main_window.moc"
