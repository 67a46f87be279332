#include "env/ctf/ctf_model.h"
#include "util/errors.h"

#include <fstream>

#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include "support/special_files.h"

#include <sys/stat.h>

using namespace ltlens;
using namespace ltlens::env::ctf;

namespace {
const char* const kPaperBoard = LTLENS_SOURCE_DIR "/resources/maps/ctf_board_0002_obj.txt";
const char* const kTinyMap = LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt";

QString cellsText(const std::vector<Cell>& cells)
{
    QStringList parts;
    for (const Cell c : cells)
        parts << QStringLiteral("(%1,%2)").arg(c.row).arg(c.col);
    return parts.join(' ');
}

std::vector<Cell> cellsWithCode(const Map& map, CellCode code)
{
    std::vector<Cell> out;
    for (int r = 0; r < map.rows(); ++r)
        for (int c = 0; c < map.cols(); ++c)
            if (map.code({r, c}) == code)
                out.push_back({r, c});
    return out;
}

int countIf(const Map& map, bool (Map::*predicate)(Cell) const)
{
    int n = 0;
    for (int r = 0; r < map.rows(); ++r)
        for (int c = 0; c < map.cols(); ++c)
            n += (map.*predicate)({r, c}) ? 1 : 0;
    return n;
}

QString parseError(const std::string& text)
{
    try {
        Map::parse(text, "board.txt");
    } catch (const InputError& e) {
        return QString::fromStdString(e.what());
    }
    return {};
}
} // namespace

class TestMap : public QObject {
    Q_OBJECT
private slots:
    void paperBoard()
    {
        const Map map = Map::load(kPaperBoard);
        QCOMPARE(map.rows(), 10);
        QCOMPARE(map.cols(), 10);
        QCOMPARE(map.fileName(), std::string(kPaperBoard));
        QCOMPARE(cellsText(cellsWithCode(map, CellCode::Obstacle)),
                 QString("(4,4) (4,5) (5,4) (5,5)"));
        QVERIFY(map.blueFlag() == (Cell{4, 9}));
        QVERIFY(map.redFlag() == (Cell{6, 1}));
        QCOMPARE(countIf(map, &Map::inBlueTerritory), 48);
        QCOMPARE(countIf(map, &Map::inRedTerritory), 48);
        QCOMPARE(countIf(map, &Map::isFree), 96);
        QCOMPARE(map.freeCells().size(), size_t(96));
        QCOMPARE(cellsText(map.redBorder()),
                 QString("(0,4) (1,4) (2,4) (3,4) (4,3) (5,3) (6,4) (7,4) (8,4) (9,4)"));
        QCOMPARE(cellsText(map.blueBorder()),
                 QString("(0,5) (1,5) (2,5) (3,5) (4,6) (5,6) (6,5) (7,5) (8,5) (9,5)"));
    }

    void cellIndices()
    {
        const Map map = Map::load(kPaperBoard);
        for (size_t k = 0; k < map.freeCells().size(); ++k)
            QCOMPARE(map.cellIndex(map.freeCells()[k]), int(k));
        QCOMPARE(map.cellIndex({0, 0}), 0);
        QCOMPARE(map.cellIndex({4, 4}), -1);
        QCOMPARE(map.cellIndex({4, 6}), 44); // 40 cells in rows 0-3, then (4,0)..(4,3)
        QCOMPARE(map.cellIndex({-1, 0}), -1);
        QCOMPARE(map.cellIndex({0, 10}), -1);
        QVERIFY(!map.isFree({10, 0}));
        QVERIFY(!map.inBlueTerritory({0, -1}));
        QVERIFY(!map.inRedTerritory({-1, 0}));
        QVERIFY_THROWS_EXCEPTION(std::out_of_range, map.code({10, 0}));
    }

    // Start markers are free cells of neither territory, and only blue/red cells make borders.
    void markersBelongToNoTerritory()
    {
        const Map map = Map::load(kTinyMap);
        QCOMPARE(map.rows(), 4);
        QCOMPARE(map.cols(), 6);
        QCOMPARE(map.freeCells().size(), size_t(23));
        QCOMPARE(countIf(map, &Map::inBlueTerritory), 10);
        QCOMPARE(countIf(map, &Map::inRedTerritory), 9);
        for (const Cell c : {Cell{0, 2}, Cell{2, 2}, Cell{1, 4}, Cell{2, 4}}) {
            QVERIFY(map.isFree(c));
            QVERIFY(!map.inBlueTerritory(c));
            QVERIFY(!map.inRedTerritory(c));
        }
        QVERIFY(map.code({0, 2}) == CellCode::RedUgv);
        QVERIFY(map.code({2, 2}) == CellCode::RedUav);
        QVERIFY(map.code({1, 4}) == CellCode::BlueUgv);
        QVERIFY(map.code({2, 4}) == CellCode::BlueUav);
        QVERIFY(map.inBlueTerritory(map.blueFlag()));
        QVERIFY(map.inRedTerritory(map.redFlag()));
        QCOMPARE(cellsText(map.redBorder()), QString("(1,1) (3,2)"));
        QCOMPARE(cellsText(map.blueBorder()), QString("(1,3) (3,3)"));
    }

    void acceptedSpellings()
    {
        // Integral floats (numpy.savetxt), CRLF line ends, tabs and trailing blank lines.
        const Map a = Map::parse("6.0\t7\r\n1.000000e+00  0e0 \r\n\r\n\n", "a.txt");
        QCOMPARE(a.rows(), 2);
        QCOMPARE(a.cols(), 2);
        QVERIFY(a.code({1, 0}) == CellCode::RedBackground);
        QVERIFY(a.code({1, 1}) == CellCode::BlueBackground);
        // Leading blank lines are skipped; rows count from the first non-blank line.
        const Map b = Map::parse("\n\n6 7\n", "b.txt");
        QCOMPARE(b.rows(), 1);
        QVERIFY(b.redFlag() == (Cell{0, 1}));
    }

    void errors_data()
    {
        QTest::addColumn<QString>("text");
        QTest::addColumn<QString>("message");
        QTest::newRow("unknown code") << "0 6\n7 9\n"
                                      << "board.txt:2:3: unknown cell code 9 (known: 0 to 8)";
        QTest::newRow("negative code") << "0 6\n7 -1\n"
                                       << "board.txt:2:3: unknown cell code -1 (known: 0 to 8)";
        QTest::newRow("fraction") << "0 6\n7 1.5\n"
                                  << "board.txt:2:3: '1.5' is not an integer cell code";
        QTest::newRow("word") << "x 6\n7 1\n"
                              << "board.txt:1:1: 'x' is not an integer cell code";
        QTest::newRow("column counts characters")
            << "0  6\n7\t  1x\n"
            << "board.txt:2:5: '1x' is not an integer cell code";
        QTest::newRow("short row") << "0 0 0 0 0 1 1 1 1 1\n6 0 0 0 0 1 1 1 1 7\n"
                                      "0 0 0 0 1 1 1 1 1\n"
                                   << "board.txt:3: row has 9 cells, expected 10";
        QTest::newRow("long row") << "6 7\n1 1 1\n"
                                  << "board.txt:2: row has 3 cells, expected 2";
        QTest::newRow("odd width")
            << "\n\n6 0 7\n"
            << "board.txt:3: the map is 3 cells wide; the width must be even";
        QTest::newRow("no blue flag") << "0 1\n7 1\n"
                                      << "board.txt: no blue flag (code 6)";
        QTest::newRow("no red flag") << "6 1\n"
                                     << "board.txt: no red flag (code 7)";
        QTest::newRow("two blue flags") << "6 7\n1 6\n"
                                        << "board.txt:2:3: second blue flag (the first is at 1:1)";
        QTest::newRow("two red flags") << "6 7\n7 1\n"
                                       << "board.txt:2:1: second red flag (the first is at 1:3)";
        QTest::newRow("empty") << ""
                               << "board.txt: empty map file";
        QTest::newRow("only blanks") << "\n  \n\t\n"
                                     << "board.txt: empty map file";
        QTest::newRow("blank line inside") << "6 7\n\n1 0\n"
                                           << "board.txt:2: blank line inside the grid";
    }

    void errors()
    {
        QFETCH(QString, text);
        QFETCH(QString, message);
        QCOMPARE(parseError(text.toStdString()), message);
    }

    void loadErrorsNameThePath()
    {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        const std::string missing = dir.filePath("missing.txt").toStdString();
        try {
            Map::load(missing);
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            QCOMPARE(std::string(e.what()), missing + ": cannot open the map file");
        }

        const std::string bad = dir.filePath("bad.txt").toStdString();
        std::ofstream(bad) << "6 7\n1 10\n";
        try {
            Map::load(bad);
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            QCOMPARE(std::string(e.what()), bad + ":2:3: unknown cell code 10 (known: 0 to 8)");
        }
    }

    // A FIFO is refused without being opened (open() would block until a writer comes), a
    // device without being read, a folder without the "empty map file" it used to give.
    void notRegularFilesAreRefusedUnread_data()
    {
        testing::addSpecialFileRows(m_dir, "map", ".txt");
    }

    void notRegularFilesAreRefusedUnread()
    {
        QFETCH(QString, path);
        QFETCH(QString, message);
        try {
            Map::load(path.toStdString());
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            QCOMPARE(QString::fromStdString(e.what()), message);
        }
    }

    // A file of another kind (a binary, a policy) named as the map: its bytes are not echoed
    // beyond a short printable excerpt.
    void foreignContentIsNotEchoed()
    {
        QVERIFY(m_dir.isValid());
        const QString path = m_dir.filePath("foreign.bin");
        {
            QFile f(path);
            QVERIFY(f.open(QIODevice::WriteOnly));
            QByteArray bytes("PK\x03\x04\x1b[31mred", 12);
            bytes += QByteArray(200, 'x');
            f.write(bytes);
        }
        try {
            Map::load(path.toStdString());
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            const QString what = QString::fromStdString(e.what());
            QCOMPARE(what, path + ":1:1: 'PK???[31mredxxxxxxxx...' is not an integer cell code");
        }
    }

private:
    QTemporaryDir m_dir;
};

QTEST_APPLESS_MAIN(TestMap)
#include "tst_map.moc"
