#pragma once
// Rows for the tests that give a reader something other than a regular file of a sane size: a
// FIFO (refused without being opened), a character device (without being read), a folder, and
// a sparse file over the 16 MiB cap of `kind` files ("experiment", "map").
#include <QFile>
#include <QString>
#include <QTemporaryDir>
#include <QtTest>

#include <sys/stat.h>

namespace ltlens::testing {

inline void addSpecialFileRows(const QTemporaryDir& dir, const QString& kind, const QString& suffix)
{
    QTest::addColumn<QString>("path");
    QTest::addColumn<QString>("message");
    QVERIFY(dir.isValid());
    const QString fifo = dir.filePath(kind + ".fifo");
    QCOMPARE(::mkfifo(fifo.toLocal8Bit().constData(), 0600), 0);
    QTest::newRow("FIFO") << fifo << fifo + ": not a regular file (a FIFO)";
    QTest::newRow("character device")
        << QString("/dev/zero") << QString("/dev/zero: not a regular file (a character device)");
    QTest::newRow("folder") << dir.path() << dir.path() + ": not a regular file (a folder)";
    const QString big = dir.filePath("big" + suffix);
    {
        QFile f(big);
        QVERIFY(f.open(QIODevice::WriteOnly));
        QVERIFY(f.resize(qint64(80) << 20)); // sparse: no 80 MiB written
    }
    QTest::newRow("too large") << big
                               << big + ": 80 MiB is larger than the 16 MiB limit for " + kind +
                                      " files";
}

} // namespace ltlens::testing
