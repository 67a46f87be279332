// Runs the real ltlens-cli binary and checks its output and exit codes.
#include "support/run_cli.h"

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include <unistd.h>

namespace {

using Result = ltlens::testing::CliResult;

Result run(const QStringList& args)
{
    return ltlens::testing::runCli(args);
}

QString valueOf(const QString& out, const QString& key)
{
    for (const auto& line : out.split('\n'))
        if (line.startsWith(key + ": "))
            return line.mid(key.size() + 2).trimmed();
    return {};
}

const QString kExperiment = LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json";

} // namespace

class TestCli : public QObject {
    Q_OBJECT
private slots:
    void helpAndVersion()
    {
        const auto help = run({"--help"});
        QCOMPARE(help.code, 0);
        QVERIFY(help.out.contains("space"));
        QVERIFY(help.out.contains("canon"));
        const auto version = run({"--version"});
        QCOMPARE(version.code, 0);
        QVERIFY(version.out.startsWith("ltlens-cli "));
    }

    void spaceCounts_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("strings");
        QTest::addColumn<QString>("classes");
        QTest::newRow("clauses") << QStringList{"--predicates", "a,b,c,d", "--clauses"} << "5248"
                                 << "1408";
        QTest::newRow("clauses unused")
            << QStringList{"--predicates", "a,b,c,d", "--clauses", "--unused"} << "6448"
            << "1840";
        QTest::newRow("no clauses")
            << QStringList{"--predicates", "a,b,c,d", "--no-clauses"} << "640"
            << "640";
        QTest::newRow("N=3") << QStringList{"--predicates", "a,b,c", "--no-clauses"} << "96"
                             << "96";
        QTest::newRow("experiment") << QStringList{kExperiment} << "5248"
                                    << "1408";
        QTest::newRow("experiment no clauses") << QStringList{kExperiment, "--no-clauses"} << "640"
                                               << "640";
    }

    void spaceCounts()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, strings);
        QFETCH(QString, classes);
        const auto r = run(QStringList{"space"} + args);
        QCOMPARE(r.code, 0);
        QCOMPARE(valueOf(r.out, "strings"), strings);
        QCOMPARE(valueOf(r.out, "classes"), classes);
    }

    // A program run from its build tree finds the bundled experiments in the sources, and every
    // command takes them by name; a name that is neither a file nor bundled is refused as a file.
    void bundledExperimentsByName()
    {
        const auto listed = run({"examples"});
        QVERIFY2(listed.code == 0, qPrintable(listed.err));
        const QString data = QDir(LTLENS_SOURCE_DIR "/resources").canonicalPath();
        QVERIFY2(listed.out.startsWith("bundled data: " + data + "\n"), qPrintable(listed.out));
        QVERIFY2(listed.out.contains("  ctf_paper  " + data +
                                     "/experiments/ctf_paper.json  (ctf-paper, ctf, 4 predicates)"),
                 qPrintable(listed.out));
        QVERIFY(listed.out.contains("  parking_paper  "));
        for (const QString name : {"ctf_paper", "ctf_paper.json"}) {
            const auto r = run({"space", name});
            QVERIFY2(r.code == 0, qPrintable(r.err));
            QCOMPARE(valueOf(r.out, "classes"), QString("1408"));
        }
        const auto missing = run({"space", "no_such_experiment"});
        QCOMPARE(missing.code, 2);
        QVERIFY2(missing.err.contains("no_such_experiment: cannot open the experiment file"),
                 qPrintable(missing.err));
        // A different data folder, and one that does not exist.
        QTemporaryDir dir;
        QVERIFY(QDir(dir.path()).mkpath("experiments") && QDir(dir.path()).mkpath("maps"));
        QVERIFY(QFile::copy(kExperiment, dir.filePath("experiments/mine.json")));
        QVERIFY(QFile::copy(LTLENS_SOURCE_DIR "/resources/maps/ctf_board_0002_obj.txt",
                            dir.filePath("maps/ctf_board_0002_obj.txt")));
        qputenv("LTLENS_DATA_DIR", dir.path().toUtf8());
        const auto other = run({"examples"});
        QVERIFY2(other.code == 0 && other.out.contains("  mine  ") &&
                     !other.out.contains("ctf_paper"),
                 qPrintable(other.out + other.err));
        qputenv("LTLENS_DATA_DIR", dir.filePath("nowhere").toUtf8());
        const auto none = run({"examples"});
        qunsetenv("LTLENS_DATA_DIR");
        QCOMPARE(none.code, 2);
        QVERIFY2(none.err.contains("no bundled data found"), qPrintable(none.err));
    }

    void spaceList()
    {
        const auto r = run({"space", "--predicates", "a,b,c", "--clauses", "--list"});
        QCOMPARE(r.code, 0);
        int rows = 0;
        for (const auto& line : r.out.split('\n'))
            if (!line.isEmpty() && line.front().isDigit() && line.contains("F("))
                ++rows;
        QCOMPARE(rows, 96);
    }

    void canonAgreesAcrossSyntaxes()
    {
        const QStringList specs{
            "F((psi_ba_rf)&(!psi_ra_bf)) & G(!psi_ba_ra|psi_ba_bt)",
            "G(psi_ba_bt or not psi_ba_ra) and F(not psi_ra_bf and psi_ba_rf)",
            QString::fromUtf8("◇(ψ_ba_rf ∧ ¬ψ_ra_bf) ∧ □(¬ψ_ba_ra ∨ ψ_ba_bt)"),
        };
        QString first;
        for (const auto& s : specs) {
            const auto r =
                run({"canon", s, "--predicates", "psi_ba_ra,psi_ba_rf,psi_ba_bt,psi_ra_bf"});
            QCOMPARE(r.code, 0);
            QCOMPARE(r.out.count('\n'), 1);
            if (first.isEmpty())
                first = r.out;
            QCOMPARE(r.out, first);
        }
        QCOMPARE(first.trimmed(), QString("F(psi_ba_rf&!psi_ra_bf) & G(!psi_ba_ra|psi_ba_bt)"));
    }

    void canonFormats()
    {
        const auto r = run({"canon", "F(a) & G(!b)", "--format", "latex"});
        QCOMPARE(r.code, 0);
        QCOMPARE(r.out.trimmed(),
                 QString("\\mathcal{F}(\\mathit{a}) \\wedge \\mathcal{G}(\\neg \\mathit{b})"));
        QCOMPARE(run({"canon", "F(a) & G(!b)", "--format", "english"}).out.trimmed(),
                 QString("Eventually, a holds. Globally, b does not hold."));
    }

    void badInputExitsTwoWithOneLine_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("fragment");
        QTest::newRow("parse error") << QStringList{"canon", "F(a & ) & G(b)"} << "column 7";
        QTest::newRow("unknown predicate")
            << QStringList{"canon", "F(a) & G(z)", "--predicates", "a,b"}
            << "unknown predicate 'z'";
        QTest::newRow("missing experiment")
            << QStringList{"space", "/nonexistent.json"} << "cannot open";
        QTest::newRow("no source")
            << QStringList{"space"} << "give an experiment file or --predicates";
        QTest::newRow("bad names")
            << QStringList{"space", "--predicates", "a,,b"} << "empty predicate name";
        QTest::newRow("too few") << QStringList{"space", "--predicates", "a"}
                                 << "at least 2 predicates";
        QTest::newRow("name not an identifier")
            << QStringList{"canon", "F(a) & G(b)", "--predicates", "a,F"}
            << "'F' is not an identifier";
        QTest::newRow("name twice") << QStringList{"canon", "F(a) & G(b)", "--predicates", "a,a"}
                                    << "predicate 'a' is defined twice";
        QTest::newRow("space of 7") << QStringList{"space", "--predicates", "a,b,c,d,e,f,g"}
                                    << "at most 6 predicates, not 7";
        QTest::newRow("key of 7") << QStringList{"canon", "F(a) & G(b)",  "--format",
                                                 "key",   "--predicates", "a,b,c,d,e,f,g"}
                                  << "canonical keys support at most 6 predicates, not 7";
        QTest::newRow("bad store") << QStringList{"runs", "/nonexistent/store.db"}
                                   << "/nonexistent/store.db: no such run store";
        QStringList many;
        for (int k = 0; k < 32; ++k)
            many << QString("p%1").arg(k);
        QTest::newRow("32 predicates")
            << QStringList{"canon", "F(p0) & G(p1)", "--predicates", many.join(',')}
            << "formula: at most 31 predicates are supported";
        // An empty part cannot be written, so the commands' own "each part needs a predicate"
        // checks are guards behind this one.
        QTest::newRow("empty part") << QStringList{"canon", "F(a) & G()", "--predicates", "a,b"}
                                    << "column 10: expected a predicate, '!' or '(' but found ')'";
        QTest::newRow("unknown format")
            << QStringList{"canon", "F(a) & G(b)", "--predicates", "a,b", "--format", "foo"}
            << "--format: foo not in";
        QTest::newRow("missing --out") << QStringList{"search", "x.json"} << "--out is required";
        QTest::newRow("zero threads")
            << QStringList{"search", "x.json", "--out", "o", "--threads", "0"} << "--threads";
        QTest::newRow("top 0") << QStringList{"runs", "x.db", "show", "1", "--top", "0"} << "--top";
        QTest::newRow("unknown command") << QStringList{"frobnicate"} << "ltlens-cli";
        QTest::newRow("unknown option") << QStringList{"space", "--bogus"} << "--bogus";
        // A range check's bound is written short, not as the 309 digits of the largest double.
        QTest::newRow("negative --seed")
            << QStringList{"search", kExperiment, "--out", "o", "--seed", "-5"}
            << "ltlens-cli: --seed: -5 is negative; give a seed from 0 to 9e18 (see ltlens-cli "
               "--help)";
        QTest::newRow("train-target --seed too large")
            << QStringList{"train-target", kExperiment, "--out",
                           "o.pt",         "--seed",    "10000000000000000000"}
            << "--seed: 10000000000000000000 is too large; give a seed from 0 to 9e18";
        QTest::newRow("bench-env --seed -5")
            << QStringList{"bench-env", "parking", "--seed", "-5"}
            << "ltlens-cli: --seed: -5 is negative; give a seed from 0 to 9e18";
        QTest::newRow("--seed not a number")
            << QStringList{"search", kExperiment, "--out", "o", "--seed", "x"}
            << "--seed: 'x' is not an integer; give a seed from 0 to 9e18";
        QTest::newRow("unknown score")
            << QStringList{"search",
                           kExperiment,
                           "--out",
                           "o",
                           "--no-store",
                           "--set",
                           "evaluation.score=regret"}
            << "evaluation.score: unknown score 'regret' (known: wkl, optimality-gap)";
        QTest::newRow("gap temperature 0")
            << QStringList{"exhaustive",
                           kExperiment,
                           "--out",
                           "o",
                           "--no-store",
                           "--set",
                           "evaluation.score=optimality-gap",
                           "--set",
                           "evaluation.gap_temperature=0"}
            << "evaluation.gap_temperature: expected \"fit\" or a temperature above 0, got 0";
        QTest::newRow("gap racing")
            << QStringList{"search",
                           "navigation_ltl",
                           "--out",
                           "o",
                           "--no-store",
                           "--set",
                           "evaluation.score=optimality-gap",
                           "--set",
                           "search.strategy=racing"}
            << "search.strategy: racing trains candidates, and evaluation.score = optimality-gap "
               "trains none (use exhaustive or auto)";
        QTest::newRow("gap states 0") << QStringList{"search",
                                                     "navigation_ltl",
                                                     "--out",
                                                     "o",
                                                     "--no-store",
                                                     "--set",
                                                     "evaluation.score=optimality-gap",
                                                     "--set",
                                                     "evaluation.gap_states=0"}
                                      << "evaluation.gap_states: value 0 is outside [1, 100000]";
        QTest::newRow("--memory-limit not a size")
            << QStringList{"search", kExperiment, "--out", "o", "--memory-limit", "lots"}
            << "ltlens-cli: --memory-limit: 'lots' is not a size (bytes with an optional K, M, G "
               "or T suffix, e.g. 8G)";
    }

    void badInputExitsTwoWithOneLine()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, fragment);
        const auto r = run(args);
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(fragment), qPrintable(r.err));
        QCOMPARE(r.err.trimmed().count('\n'), 0);
        QVERIFY2(r.err.size() < 300, qPrintable(r.err)); // no 309-digit bounds
    }

    // An output path that cannot take the results is refused before anything runs: one line,
    // exit 2, nothing on stdout, no progress, the file in the way unchanged.
    void anUnusableOutputPathIsRefusedBeforeTheRun_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("expected");
        const QString file = "@FILE@";
        QTest::newRow("search --no-store")
            << QStringList{"search", kExperiment, "--no-store", "--out", file}
            << "--out @FILE@: is a file, not a folder";
        QTest::newRow("exhaustive") << QStringList{"exhaustive", kExperiment, "--out", file}
                                    << "--out @FILE@: is a file, not a folder";
        QTest::newRow("landscape --store")
            << QStringList{"landscape", kExperiment, "--store", "@DIR@/s.db", "--out", file}
            << "--out @FILE@: is a file, not a folder";
        QTest::newRow("runs export")
            << QStringList{"runs", "@DIR@/none.db", "export", "1", "--out", file}
            << "--out @FILE@: is a file, not a folder";
        QTest::newRow("evaluate --states under a file")
            << QStringList{"evaluate", kExperiment,
                           "--spec",   "F(psi_ba_rf) & G(!psi_ba_ra)",
                           "--states", file + "/states.csv"}
            << "--states @FILE@/states.csv: cannot write (Not a directory)";
        QTest::newRow("train-target --out under a file")
            << QStringList{"train-target", kExperiment,   "--spec", "F(psi_ba_rf) & G(!psi_ba_ra)",
                           "--out",        file + "/t.pt"}
            << "--out @FILE@/t.pt: cannot write (Not a directory)";
        QTest::newRow("train-target --curve under a file")
            << QStringList{"train-target", kExperiment,  "--spec",  "F(psi_ba_rf) & G(!psi_ba_ra)",
                           "--out",        "@DIR@/t.pt", "--curve", file + "/c.csv"}
            << "--curve @FILE@/c.csv: cannot write (Not a directory)";
    }

    void anUnusableOutputPathIsRefusedBeforeTheRun()
    {
        QFETCH(QStringList, args);
        QFETCH(QString, expected);
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        const QString file = dir.filePath("a_file");
        {
            QFile f(file);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("keep");
        }
        for (auto& a : args)
            a.replace("@FILE@", file).replace("@DIR@", dir.path());
        const auto r = run(args);
        QCOMPARE(r.code, 2);
        QCOMPARE(r.err, "ltlens-cli: " + QString(expected).replace("@FILE@", file) + "\n");
        QVERIFY(r.out.isEmpty());
        QFile f(file);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), QByteArray("keep"));
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden | QDir::NoDotAndDotDot),
                 QStringList{"a_file"});
    }

    // A folder in which no file can be created: found with a probe file before the run. Root
    // may write anywhere, so as root the command runs as user "nobody" (setpriv).
    void anOutputFolderNobodyMayWriteIsRefused()
    {
        QTemporaryDir dir;
        QVERIFY(dir.isValid());
        const QString folder = dir.filePath("ro");
        QVERIFY(QDir().mkpath(folder));
        QVERIFY(QFile::setPermissions(dir.path(), QFile::ReadOwner | QFile::WriteOwner |
                                                      QFile::ExeOwner | QFile::ExeOther));
        QVERIFY(QFile::setPermissions(folder, QFile::ReadOwner | QFile::ExeOwner |
                                                  QFile::ReadOther | QFile::ExeOther));
        const QStringList args{"search", kExperiment, "--no-store", "--out", folder};
        QProcess p;
        if (geteuid() == 0)
            p.start("setpriv", QStringList{"--reuid=65534", "--regid=65534", "--clear-groups",
                                           LTLENS_CLI_PATH} +
                                   args);
        else
            p.start(LTLENS_CLI_PATH, args);
        QVERIFY(p.waitForFinished(ltlens::testing::scaledMs(60000)));
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QFile::setPermissions(folder, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
        QCOMPARE(p.exitCode(), 2);
        QCOMPARE(err, "ltlens-cli: --out " + folder +
                          ": cannot write in the folder (Permission denied)\n");
        QVERIFY(QDir(folder).isEmpty(QDir::AllEntries | QDir::Hidden | QDir::NoDotAndDotDot));
    }

    void badExperimentFile()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath("bad.json");
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(R"({"environment": {"map": "m"}, "predicates": [], "search": {"starts": "x"}})");
        f.close();
        const auto r = run({"space", path});
        QCOMPARE(r.code, 2);
        QVERIFY2(r.err.contains(path + ": predicates: at least 2 predicates"), qPrintable(r.err));
    }

    // An environment's own settings error comes after the file and the field, exit 2.
    void badEnvironmentSettings()
    {
        QTemporaryDir dir;
        const QString path = dir.filePath("lot.json");
        QFile f(path);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write(R"({"environment": {"type": "parking", "settings": {"start": {"x": [-40, 0]}}},
                   "predicates": [{"name": "a", "feature": "d_ego_goal", "threshold": 1},
                                  {"name": "b", "feature": "d_ego_wall", "threshold": 4}]})");
        f.close();
        const auto r = run({"space", path});
        QCOMPARE(r.code, 2);
        QCOMPARE(r.err, "ltlens-cli: " + path +
                            ": environment.settings: parking: start.x: must lie inside the walls "
                            "(|x| < 34.5, their inner faces), got [-40, 0]\n");
    }
};

QTEST_GUILESS_MAIN(TestCli)
#include "tst_cli.moc"
