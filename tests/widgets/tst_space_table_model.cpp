#include "space_table_model.h"

#include <QAbstractItemModelTester>
#include <QtTest>

using namespace ltlens;

class TestSpaceTableModel : public QObject {
    Q_OBJECT
private slots:
    void showsEveryClass()
    {
        widgets::SpaceTableModel model;
        QAbstractItemModelTester tester(&model, QAbstractItemModelTester::FailureReportingMode::QtTest);
        QCOMPARE(model.rowCount(), 0);
        auto space = std::make_shared<logic::ExplanationSpace>(logic::SpaceOptions{3, true, false},
                                                               std::vector<std::string>{"a", "b", "c"});
        model.setSpace(space);
        QCOMPARE(model.rowCount(), 96);
        QCOMPARE(model.columnCount(), int(widgets::SpaceTableModel::ColumnCount));
        const QString first = model.index(0, widgets::SpaceTableModel::Reference).data().toString();
        QVERIFY(first.startsWith("F("));
        int vectors = 0;
        for (int r = 0; r < model.rowCount(); ++r)
            vectors += model.index(r, widgets::SpaceTableModel::BitVectors).data().toInt();
        QCOMPARE(qint64(vectors), space->bitVectorCount());
    }
};

QTEST_MAIN(TestSpaceTableModel)
#include "tst_space_table_model.moc"
