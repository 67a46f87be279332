// A formula nested deeper than the parser allows, or longer than it reads, is one line and exit
// status 2 through every entry point that reads a formula: canon, --spec, an experiment's
// target.spec, a policy file's spec and a spec stored in a run store. Before the parser was
// bounded, 15,000 nested parentheses or 100,000 '!' crashed the process with SIGSEGV.
#include "support/run_cli.h"

#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>

#include <sqlite3.h>

using namespace ltlens;
using testing::runCli;

namespace {

const char* const kExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";
const char* const kMap = LTLENS_SOURCE_DIR "/resources/maps/ctf_board_0002_obj.txt";

QString nested(int depth)
{
    return "F(" + QString(depth, '(') + "psi_ba_rf" + QString(depth, ')') + ") & G(psi_ba_ra)";
}

// 15,000 parentheses: short enough to be read, far too deep to be parsed.
const QString kDeep = nested(7000);

void requireOneLine(const testing::CliResult& r, const QString& prefix, const QString& fragment)
{
    QVERIFY2(r.code == 2, qPrintable(QString::number(r.code) + ": " + r.err));
    QCOMPARE(r.err.count('\n'), 1);
    QVERIFY2(r.err.startsWith("ltlens-cli: " + prefix), qPrintable(r.err));
    QVERIFY2(r.err.contains(fragment), qPrintable(r.err));
}

bool execSql(const QString& db, const QString& sql)
{
    sqlite3* h = nullptr;
    bool ok = sqlite3_open(db.toUtf8().constData(), &h) == SQLITE_OK &&
              sqlite3_exec(h, sql.toUtf8().constData(), nullptr, nullptr, nullptr) == SQLITE_OK;
    sqlite3_close(h);
    return ok;
}

} // namespace

class TestDeepInput : public QObject {
    Q_OBJECT

    QTemporaryDir m_dir;

private slots:
    void canonAndSpecOptions_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("prefix");
        QTest::addColumn<QString>("fragment");
        const QString deepNot = "F(" + QString(100000, '!') + "psi_ba_rf) & G(psi_ba_ra)";
        QTest::newRow("canon, 15,000 parentheses") << QStringList{"canon", kDeep} << "formula: "
                                                   << "nests deeper than 256 levels";
        QTest::newRow("canon, 100,000 negations") << QStringList{"canon", deepNot} << "formula: "
                                                  << "the limit is 16384";
        QTest::newRow("evaluate --spec")
            << QStringList{"evaluate", kExperiment, "--spec", kDeep} << "--spec: "
            << "nests deeper than 256 levels";
        QTest::newRow("train-target --spec")
            << QStringList{"train-target", kExperiment, "--spec",
                           kDeep,          "--out",     m_dir.filePath("never.ltp")}
            << "--spec: "
            << "nests deeper than 256 levels";
    }

    void canonAndSpecOptions()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, prefix);
        QFETCH(QString, fragment);
        requireOneLine(runCli(args), prefix, fragment);
        QVERIFY(!QFile::exists(m_dir.filePath("never.ltp")));
    }

    // 10^6 parentheses exceed what one command-line argument may hold; a file holds them.
    void experimentTargetSpec_data()
    {
        QTest::addColumn<int>("depth");
        QTest::addColumn<QString>("fragment");
        QTest::newRow("15,000 parentheses") << 7000 << "nests deeper than 256 levels";
        QTest::newRow("10^6 parentheses") << 500000 << "bytes long; the limit is 16384";
    }

    void experimentTargetSpec()
    {
        QFETCH(int, depth);
        QFETCH(QString, fragment);
        QJsonObject ex = QJsonDocument::fromJson([] {
                             QFile f(kExperiment);
                             f.open(QIODevice::ReadOnly);
                             return f.readAll();
                         }())
                             .object();
        QJsonObject env = ex["environment"].toObject();
        env["map"] = kMap;
        ex["environment"] = env;
        ex["target"] = QJsonObject{{"spec", nested(depth)}};
        const QString file = m_dir.filePath("deep_target.json");
        QFile out(file);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(QJsonDocument(ex).toJson());
        out.close();
        requireOneLine(runCli({"evaluate", file, "--spec", "F(psi_ba_rf) & G(!psi_ba_ra)"}),
                       file + ": target.spec: ", fragment);
    }

    // The spec in a weights-only policy's header.
    void policyFileSpec()
    {
        const QString policy = m_dir.filePath("table.ltp");
        const auto trained = runCli({"train-target", kExperiment, "--spec",
                                     "F(psi_ba_rf) & G(!psi_ba_ra)", "--out", policy});
        QVERIFY2(trained.code == 0, qPrintable(trained.err));
        QFile in(policy);
        QVERIFY(in.open(QIODevice::ReadOnly));
        const QByteArray bytes = in.readAll();
        in.close();
        const int firstNewline = bytes.indexOf('\n'),
                  secondNewline = bytes.indexOf('\n', firstNewline + 1);
        const int size = bytes.mid(firstNewline + 1, secondNewline - firstNewline - 1).toInt();
        QJsonObject header = QJsonDocument::fromJson(bytes.mid(secondNewline + 1, size)).object();
        QVERIFY(header.contains("spec"));
        header["spec"] = kDeep;
        const QByteArray newHeader = QJsonDocument(header).toJson(QJsonDocument::Compact);
        const QString deep = m_dir.filePath("deep_spec.ltp");
        QFile out(deep);
        QVERIFY(out.open(QIODevice::WriteOnly));
        out.write(bytes.left(firstNewline + 1) + QByteArray::number(newHeader.size()) + "\n" +
                  newHeader + bytes.mid(secondNewline + 1 + size));
        out.close();
        requireOneLine(runCli({"evaluate", kExperiment, "--policy", deep, "--spec",
                               "F(psi_ba_rf) & G(!psi_ba_ra)"}),
                       deep + ": spec: ", "nests deeper than 256 levels");
    }

    void storedSpec()
    {
        const QString out = m_dir.filePath("run");
        const auto searched =
            runCli({"search", kExperiment, "--starts", "1", "--out", out, "--quiet"});
        QVERIFY2(searched.code == 0, qPrintable(searched.err));
        const QString db = out + "/store.db";
        QVERIFY(execSql(db, "UPDATE targets SET spec = '" + kDeep + "'"));
        requireOneLine(runCli({"runs", db, "show", "1"}), db, "nests deeper than 256 levels");
    }
};

QTEST_GUILESS_MAIN(TestDeepInput)
#include "tst_deep_input.moc"
