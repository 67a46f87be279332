// End to end on the tiny capture-the-flag map: ltlens-cli search, exhaustive and train-target
// find the target, and bad inputs exit with status 2 and one line naming the culprit.
// torch must come before Qt, whose `slots` macro breaks torch's headers.
// clang-format off
#include <torch/script.h>
// clang-format on

#include "experiment/experiment.h"
#include "logic/parser.h"
#include "support/csv_file.h"
#include "support/json_file.h"
#include "support/run_cli.h"

#include <chrono>
#include <csignal>
#include <nlohmann/json.hpp>
#include <thread>

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include <sys/stat.h>

using nlohmann::json;

namespace {

const char* const kTinyMap = LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt";
const char* const kTarget =
    "G(psi_ba_bt | !psi_ba_ra) & F(!psi_ra_bf & psi_ba_rf)"; // not canonical
const QStringList kOutputs{"results.json", "evaluations.csv", "searches.csv", "table.md",
                           "table.tex"};

using Result = ltlens::testing::CliResult;

Result run(const QStringList& args)
{
    return ltlens::testing::runCli(args);
}

json experimentJson()
{
    return {
        {"name", "tiny"},
        {"environment",
         {{"type", "ctf"}, {"map", kTinyMap}, {"max_steps", 200}, {"red_policy", "patrol"}}},
        {"predicates",
         {{{"name", "psi_ba_ra"}, {"feature", "d_ba_ra"}, {"threshold", 1.5}},
          {{"name", "psi_ba_rf"}, {"feature", "d_ba_rf"}, {"threshold", 1.0}},
          {{"name", "psi_ba_bt"}, {"feature", "d_ba_bt"}, {"threshold", 1.0}},
          {{"name", "psi_ra_bf"}, {"feature", "d_ra_bf"}, {"threshold", 1.0}}}},
        {"target", {{"spec", kTarget}}},
        {"learner", {{"type", "soft-vi"}, {"gamma", 0.99}, {"temperature", 0.003}}},
        {"search", {{"strategy", "paper"}, {"starts", 4}, {"clauses", false}, {"seed", 5}}},
    };
}

bool writeText(const QString& path, const QByteArray& text)
{
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly))
        return false;
    return f.write(text) == text.size();
}

using ltlens::testing::readCsv;
using ltlens::testing::readJson;

} // namespace

class TestCtfSearch : public QObject {
    Q_OBJECT
private slots:
    void initTestCase()
    {
        QVERIFY(m_dir.isValid());
        m_experiment = m_dir.filePath("tiny.json");
        QVERIFY(writeText(m_experiment, QByteArray::fromStdString(experimentJson().dump(2))));
        const auto ex = ltlens::loadExperiment(m_experiment.toStdString());
        m_predicates = ex.predicates;
        m_targetKey =
            ltlens::logic::canonicalKey(ltlens::logic::parseExplanation(kTarget, m_predicates));
    }

    void searchFindsTheTarget()
    {
        const QString out = m_dir.filePath("search");
        const auto r = run({"search", m_experiment, "--out", out, "--threads", "2", "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        for (const auto& name : kOutputs)
            QVERIFY2(QFile::exists(out + "/" + name), qPrintable(name));
        const json j = readJson(out + "/results.json");
        QVERIFY(j.is_object());
        QCOMPARE(j.at("command").get<std::string>(), std::string("search"));
        QCOMPARE(int(j.at("searches").size()), 4);
        QCOMPARE(j.at("space").at("classes").get<int>(), 640);
        QVERIFY(keyOf(j.at("best").at("spec")) == m_targetKey);
        QVERIFY(keyOf(j.at("target_spec")) == m_targetKey);
        QVERIFY(j.at("best").at("is_target").get<bool>());
        QVERIFY(j.at("best").at("wkl").get<double>() < 1e-9);
        // A local search looks at part of the space only.
        QVERIFY(int(j.at("evaluations").size()) < 640);
        QVERIFY(r.out.contains("(found)"));
        // Same command, one thread: the same answer and the same searches.
        const QString out1 = m_dir.filePath("search1");
        QCOMPARE(run({"search", m_experiment, "--out", out1, "--threads", "1", "--quiet"}).code, 0);
        const json j1 = readJson(out1 + "/results.json");
        QVERIFY(j1.at("searches") == j.at("searches"));
        QVERIFY(j1.at("best").at("spec") == j.at("best").at("spec"));
    }

    void exhaustiveRanksTheTargetFirst()
    {
        const QString out = m_dir.filePath("exhaustive");
        const auto r = run({"exhaustive", m_experiment, "--out", out, "--threads", "2", "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        for (const auto& name : kOutputs)
            QVERIFY2(QFile::exists(out + "/" + name), qPrintable(name));
        const json j = readJson(out + "/results.json");
        const json& evals = j.at("evaluations");
        QCOMPARE(int(evals.size()), 640);
        QVERIFY(keyOf(evals[0].at("spec")) == m_targetKey);
        QVERIFY(evals[0].at("passed_filter").get<bool>());
        QVERIFY(evals[1].at("wkl").get<double>() > evals[0].at("wkl").get<double>());
        QVERIFY(r.out.contains("target rank: 1 of 640"));
    }

    void evaluateWritesTheStatesBehindTheWkl()
    {
        const QString states = m_dir.filePath("states.csv");
        const QString storeFile = m_dir.filePath("states_store.db");
        // Not the target spec, whose wKL against its own soft-VI target is zero.
        const QStringList args{"evaluate", m_experiment, "--spec",  "F(psi_ba_rf) & G(!psi_ba_ra)",
                               "--json",   "--store",    storeFile, "--states"};
        const auto r = run(args + QStringList{states});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json e = json::parse(r.out.toStdString());
        QVERIFY(!e.at("from_store").get<bool>());

        QList<QStringList> rows = readCsv(states);
        QVERIFY(!rows.isEmpty());
        const QStringList header = rows.takeFirst();
        QCOMPARE(header.mid(0, 6),
                 (QStringList{"rank", "state", "caption", "weight", "kl", "contribution"}));
        QCOMPARE(header.mid(6, 4),
                 (QStringList{"rho psi_ba_ra", "rho psi_ba_rf", "rho psi_ba_bt", "rho psi_ra_bf"}));
        QCOMPARE(header.mid(10),
                 (QStringList{"target stay", "target left", "target down", "target right",
                              "target up", "candidate stay", "candidate left", "candidate down",
                              "candidate right", "candidate up"}));
        QCOMPARE(rows.size(), e.at("evaluated_states").get<int>());
        // The contributions add up to the printed wKL and come largest first; each
        // distribution sums to one; the caption names both agents' cells.
        const QRegularExpression caption(R"(^b\(\d+,\d+\) r\(\d+,\d+\)( dead)?$)");
        double sum = 0.0, previous = 1e300;
        for (const auto& v : rows) {
            QCOMPARE(v.size(), header.size());
            QVERIFY2(caption.match(v[2]).hasMatch(), qPrintable(v[2]));
            const double contribution = v[5].toDouble();
            QVERIFY(contribution <= previous);
            QVERIFY(std::abs(contribution - v[3].toDouble() * v[4].toDouble()) <=
                    1e-8 * std::max(1e-12, contribution));
            previous = contribution;
            sum += contribution;
            double target = 0.0, candidate = 0.0;
            for (int k = 0; k < 5; ++k) {
                target += v[10 + k].toDouble();
                candidate += v[15 + k].toDouble();
            }
            QVERIFY(std::abs(target - 1.0) < 1e-6 && std::abs(candidate - 1.0) < 1e-6);
        }
        QVERIFY(e.at("wkl").get<double>() > 0.0);
        QVERIFY2(std::abs(sum - e.at("wkl").get<double>()) < 1e-6 * e.at("wkl").get<double>(),
                 qPrintable(QString("%1 vs %2").arg(sum).arg(e.at("wkl").get<double>())));

        // A second time the store answers, with the same states.
        const QString again = m_dir.filePath("states_again.csv");
        const auto r2 = run(args + QStringList{again});
        QVERIFY2(r2.code == 0, qPrintable(r2.err));
        QVERIFY(json::parse(r2.out.toStdString()).at("from_store").get<bool>());
        QCOMPARE(readCsv(again), readCsv(states));
    }

    void ppoTargetAndThePapersPipelineRunEndToEnd()
    {
        // A PPO target: a real network policy, exactly evaluated on every state.
        const QString policy = m_dir.filePath("ppo_target.pt");
        const QString curve = m_dir.filePath("ppo_curve.csv");
        const auto t = run({"train-target", m_experiment, "--spec", kTarget, "--learner", "ppo",
                            "--seed", "3", "--set", "learner.ppo.steps=120000", "--curve", curve,
                            "--out", policy, "--quiet"});
        QVERIFY2(t.code == 0, qPrintable(t.err));
        QVERIFY(t.out.contains("with ppo (seed 3)"));
        QVERIFY(t.out.contains("steps/s"));
        const QRegularExpression ret("expected return ([0-9.e-]+)");
        const auto m = ret.match(t.out);
        QVERIFY2(m.hasMatch(), qPrintable(t.out));
        // It learnt the task: the exact soft-optimal policy gets 0.86, a random one far less.
        QVERIFY2(m.captured(1).toDouble() > 0.5, qPrintable(t.out));
        QFile curveFile(curve);
        QVERIFY(curveFile.open(QIODevice::ReadOnly));
        QVERIFY(curveFile.readAll().count('\n') >= 10);
        const auto ev =
            run({"evaluate", m_experiment, "--policy", policy, "--spec", kTarget, "--json"});
        QVERIFY2(ev.code == 0, qPrintable(ev.err));
        const json e = json::parse(ev.out.toStdString());
        QVERIFY(std::isfinite(e.at("wkl").get<double>()));

        // The paper's pipeline: PPO replicates for every candidate, the most entropic kept.
        const QString out = m_dir.filePath("paper_pipeline");
        const QStringList pipeline{"search",
                                   m_experiment,
                                   "--policy",
                                   policy,
                                   "--quiet",
                                   "--set",
                                   "learner.type=ppo",
                                   "--set",
                                   "learner.ppo.steps=2048",
                                   "--set",
                                   "learner.ppo.replicates=2",
                                   "--set",
                                   "search.starts=1",
                                   "--set",
                                   "search.max_steps=1",
                                   "--set",
                                   "search.extension_steps=0"};
        const auto r = run(pipeline + QStringList{"--out", out, "--threads", "2"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json j = readJson(out + "/results.json");
        QVERIFY(j.at("evaluations").size() > 3);
        for (const auto& c : j.at("evaluations")) {
            QCOMPARE(c.at("learner").get<std::string>(), std::string("ppo"));
            QVERIFY(std::isfinite(c.at("wkl").get<double>()));
            // Both replicates are reported; the kept one is the more entropic and gives the wKL.
            const auto wkls = c.at("replicate_wkl").get<std::vector<double>>();
            const auto entropies = c.at("replicate_entropy").get<std::vector<double>>();
            QCOMPARE(wkls.size(), size_t(2));
            QCOMPARE(entropies.size(), size_t(2));
            const int kept = c.at("kept_replicate").get<int>();
            QCOMPARE(kept, entropies[1] > entropies[0] ? 1 : 0);
            QCOMPARE(c.at("wkl").get<double>(), wkls[size_t(kept)]);
        }
        QCOMPARE(j.at("experiment").at("learner").at("ppo").at("replicates").get<int>(), 2);
        // Seeds come from the formula, not the thread: one thread gives the same numbers.
        const QString out1 = m_dir.filePath("paper_pipeline_1");
        const auto r1 = run(pipeline + QStringList{"--out", out1, "--threads", "1"});
        QVERIFY2(r1.code == 0, qPrintable(r1.err));
        const json j1 = readJson(out1 + "/results.json");
        QVERIFY(j1.at("searches") == j.at("searches"));

        const auto bad = run({"train-target", m_experiment, "--spec", kTarget, "--learner", "dqn",
                              "--out", m_dir.filePath("x.pt")});
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.contains("learner.type: unknown learner 'dqn' (known: soft-vi, ppo, sac)"),
                 qPrintable(bad.err));
        const auto sac = run({"train-target", m_experiment, "--spec", kTarget, "--learner", "sac",
                              "--out", m_dir.filePath("y.pt")});
        QCOMPARE(sac.code, 2);
        QVERIFY2(sac.err.contains("learner sac needs continuous actions"), qPrintable(sac.err));
        QVERIFY(!QFile::exists(m_dir.filePath("y.pt")));
    }

    void trainedPolicyGivesTheSameAnswer()
    {
        const QString policy = m_dir.filePath("target.pt");
        const auto t = run({"train-target", m_experiment, "--spec", kTarget, "--out", policy});
        QVERIFY2(t.code == 0, qPrintable(t.err));
        QVERIFY(QFile::exists(policy));
        const QString out = m_dir.filePath("search_policy");
        const auto r = run({"search", m_experiment, "--policy", policy, "--out", out, "--threads",
                            "2", "--quiet"});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const json j = readJson(out + "/results.json");
        QVERIFY(QString::fromStdString(j.at("target").get<std::string>()).contains("target.pt"));
        // The spec comes from the policy file's attribute.
        QVERIFY(keyOf(j.at("target_spec")) == m_targetKey);
        QVERIFY(keyOf(j.at("best").at("spec")) == m_targetKey);
        QVERIFY(j.at("best").at("wkl").get<double>() < 1e-6); // float32 storage
    }

    // train-target writes the weights-only format unless asked for TorchScript; both files give
    // the same wKL for a candidate.
    void trainTargetWritesWeightsOnlyByDefault()
    {
        const QString weights = m_dir.filePath("default.ltp"), script = m_dir.filePath("ts.pt");
        QVERIFY(run({"train-target", m_experiment, "--spec", kTarget, "--out", weights}).code == 0);
        QVERIFY(run({"train-target", m_experiment, "--spec", kTarget, "--out", script, "--format",
                     "torchscript"})
                    .code == 0);
        QFile w(weights), t(script);
        QVERIFY(w.open(QIODevice::ReadOnly) && t.open(QIODevice::ReadOnly));
        QVERIFY(w.read(16) == "ltlens-policy 1\n");
        QVERIFY(t.read(2) == "PK"); // a zip archive
        const auto wkl = [&](const QString& policy) {
            const auto r = run({"evaluate", m_experiment, "--policy", policy, "--spec",
                                "F(psi_ba_rf) & G(!psi_ba_ra)", "--json"});
            return json::parse(r.out.toStdString()).at("wkl").get<double>();
        };
        QCOMPARE(wkl(weights), wkl(script));
    }

    void badInputsExitTwoWithOneLine_data()
    {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QStringList>("fragments");

        // A map with code 9 at line 2, column 5.
        const QString badMap = m_dir.filePath("bad_map.txt");
        QVERIFY(writeText(badMap, "1 1 4 0 0 0\n7 1 9 0 2 6\n1 1 5 0 3 0\n1 1 1 0 0 0\n"));
        json ex = experimentJson();
        ex["environment"]["map"] = badMap.toStdString();
        const QString badMapExp = writeExperiment("bad_map.json", ex);
        QTest::newRow("broken map") << QStringList{"evaluate", badMapExp, "--spec", kTarget}
                                    << QStringList{badMap + ":2:5:", "unknown cell code 9"};

        ex = experimentJson();
        ex["predicates"].push_back({{"name", "psi_x"}, {"feature", "d_zz"}, {"threshold", 1.0}});
        const QString featureExp = writeExperiment("feature.json", ex);
        QTest::newRow("unknown feature")
            << QStringList{"search", featureExp, "--out", m_dir.filePath("x1"), "--quiet"}
            << QStringList{"feature.json: predicates[4].feature: unknown feature 'd_zz' for ctf"};

        QTest::newRow("unknown predicate in --spec")
            << QStringList{"evaluate", m_experiment, "--spec", "F(psi_ba_rf) & G(!psi_zz)"}
            << QStringList{"--spec", "unknown predicate 'psi_zz'"};

        const QString wide = m_dir.filePath("wide.pt");
        writeWidePolicy(wide);
        QTest::newRow("policy obs_dim")
            << QStringList{"search", m_experiment,         "--policy", wide,
                           "--out",  m_dir.filePath("x2"), "--quiet"}
            << QStringList{wide + ":", "obs_dim 7"};

        ex = experimentJson();
        ex["search"]["starts"] = "four";
        const QString typeExp = writeExperiment("type.json", ex);
        QTest::newRow("wrong type")
            << QStringList{"search", typeExp, "--out", m_dir.filePath("x3"), "--quiet"}
            << QStringList{typeExp + ":", "search.starts", "expected an integer"};

        ex = experimentJson();
        ex["learner"]["temprature"] = 0.01;
        const QString fieldExp = writeExperiment("field.json", ex);
        QTest::newRow("unknown field")
            << QStringList{"exhaustive", fieldExp, "--out", m_dir.filePath("x4"), "--quiet"}
            << QStringList{fieldExp + ":", "learner.temprature", "unknown field"};

        const QString garbage = m_dir.filePath("garbage.pt");
        QVERIFY(writeText(garbage, QByteArray("not a policy\n\x01\x02\x03", 16)));
        QTest::newRow("not a policy")
            << QStringList{"search", m_experiment,         "--policy", garbage,
                           "--out",  m_dir.filePath("x5"), "--quiet"}
            << QStringList{garbage + ":", "not a TorchScript policy file"};

        const QString fourActions = m_dir.filePath("four_actions.pt");
        writePolicy(fourActions, 5, 4, "torch.zeros([obs.size(0), 4])");
        QTest::newRow("policy action count")
            << QStringList{"evaluate", m_experiment, "--policy", fourActions, "--spec", kTarget}
            << QStringList{fourActions + ":", "action_dim 4"};

        const QString nan = m_dir.filePath("nan.pt");
        writePolicy(nan, 5, 5, "torch.full([obs.size(0), 5], float('nan'))");
        QTest::newRow("policy outputs NaN")
            << QStringList{"evaluate", m_experiment, "--policy", nan, "--spec", kTarget}
            << QStringList{nan + ":", "NaN"};

        ex = experimentJson();
        ex["target"]["spec"] = "F(psi_zz) & G(psi_ba_ra)";
        const QString specExp = writeExperiment("target_spec.json", ex);
        QTest::newRow("target spec")
            << QStringList{"evaluate", specExp, "--spec", kTarget}
            << QStringList{specExp + ": target.spec: column 3: unknown predicate 'psi_zz'"};

        ex = experimentJson();
        ex.erase("target");
        const QString noTargetExp = writeExperiment("no_target.json", ex);
        QTest::newRow("no target")
            << QStringList{"evaluate", noTargetExp, "--spec", kTarget}
            << QStringList{noTargetExp + ": target: give a policy file (target.policy or "
                                         "--policy) or a spec (target.spec)"};

        ex = experimentJson();
        ex["evaluation"] = {{"states", "both-non-trap"}};
        const QString bothExp = writeExperiment("both.json", ex);
        const QString uniform = m_dir.filePath("uniform.pt"); // no spec attribute
        writePolicy(uniform, 5, 5, "torch.zeros([obs.size(0), 5])");
        QTest::newRow("both-non-trap without a spec")
            << QStringList{"evaluate", bothExp, "--policy", uniform, "--spec", kTarget}
            << QStringList{"evaluation.states = both-non-trap needs the target's spec"};

        // 182 x 180 free cells: more than the exact model's 32000. Red territory on the left.
        QByteArray big;
        for (int r = 0; r < 182; ++r) {
            for (int c = 0; c < 180; ++c) {
                const char* code = c < 90 ? "1" : "0";
                if (r == 0 && c <= 2)
                    code = c == 0 ? "7" : (c == 1 ? "4" : "5");
                else if (r == 181 && c >= 177)
                    code = c == 179 ? "6" : (c == 178 ? "2" : "3");
                big += code;
                big += c + 1 < 180 ? " " : "\n";
            }
        }
        const QString bigMap = m_dir.filePath("big_map.txt");
        QVERIFY(writeText(bigMap, big));
        ex = experimentJson();
        ex["environment"]["map"] = bigMap.toStdString();
        const QString bigExp = writeExperiment("big.json", ex);
        QTest::newRow("map too large")
            << QStringList{"evaluate", bigExp, "--spec", kTarget}
            << QStringList{bigMap + ": the capture-the-flag model of this map (32,760 free cells) "
                                    "needs about ",
                           "; the memory limit is 8.0 GiB (set LTLENS_MEMORY_LIMIT or "
                           "--memory-limit)"};
        QTest::newRow("--memory-limit")
            << QStringList{"evaluate", m_experiment, "--spec", kTarget, "--memory-limit", "64K"}
            << QStringList{kTinyMap + QString(": the capture-the-flag model of this map (23 free "
                                              "cells) needs about "),
                           "; the memory limit is 64 KiB"};
        // 1,000 layers of 4,096: refused before a single layer is initialised.
        QStringList layers;
        for (int k = 0; k < 1000; ++k)
            layers << "4096";
        QTest::newRow("ppo hidden")
            << QStringList{"train-target", m_experiment,
                           "--learner",    "ppo",
                           "--spec",       kTarget,
                           "--set",        "learner.ppo.hidden=[" + layers.join(',') + "]",
                           "--out",        m_dir.filePath("deep.pt")}
            << QStringList{m_experiment + ": learner.ppo.hidden: PPO training (mostly its "
                                          "networks) needs about ",
                           "the memory limit is 8.0 GiB"};

        // Paths that are not regular files: refused by stat, never opened (a FIFO would block
        // in open()) or read (a device never ends).
        const QString fifo = m_dir.filePath("board.fifo");
        QCOMPARE(::mkfifo(fifo.toLocal8Bit().constData(), 0600), 0);
        const QString folder = m_dir.filePath("a_folder");
        QVERIFY(QDir().mkpath(folder));
        const QString foreign = m_dir.filePath("foreign.bin");
        QVERIFY(writeText(foreign, QByteArray("\x7f"
                                              "ELF\x02\x01\x01") +
                                       QByteArray(100, 'A')));
        const std::vector<std::pair<QString, QString>> notMaps{
            {fifo, fifo + ": not a regular file (a FIFO)"},
            {"/dev/zero", "/dev/zero: not a regular file (a character device)"},
            {folder, folder + ": not a regular file (a folder)"},
            {foreign, foreign + ":1:1: '?ELF???AAAAAAAAAAAAA...' is not an integer cell code"}};
        const char* const kinds[] = {"FIFO", "device", "folder", "binary"};
        for (size_t k = 0; k < notMaps.size(); ++k) {
            ex = experimentJson();
            ex["environment"]["map"] = notMaps[k].first.toStdString();
            const QString exp = writeExperiment(QString("not_a_map_%1.json").arg(k), ex);
            QTest::newRow(qPrintable(QString("map is a %1").arg(kinds[k])))
                << QStringList{"evaluate", exp, "--spec", kTarget}
                << QStringList{notMaps[k].second};
            if (k < 3)
                QTest::newRow(qPrintable(QString("experiment is a %1").arg(kinds[k])))
                    << QStringList{"evaluate", notMaps[k].first, "--spec", kTarget}
                    << QStringList{notMaps[k].second};
        }

        QTest::newRow("train-target --spec")
            << QStringList{"train-target", m_experiment,
                           "--spec",       "F(psi_zz) & G(psi_ba_ra)",
                           "--out",        m_dir.filePath("t.pt")}
            << QStringList{"ltlens-cli: --spec: column 3: unknown predicate 'psi_zz'"};
        QTest::newRow("bench-learners --spec")
            << QStringList{"bench-learners", m_experiment, "--spec", "F(psi_ba_rf) &"}
            << QStringList{"ltlens-cli: --spec: column"};
        const QString unwritable = m_dir.filePath("missing/t.pt");
        QTest::newRow("train-target --out unwritable")
            << QStringList{"train-target", m_experiment, "--spec", kTarget, "--out", unwritable}
            << QStringList{"--out " + unwritable + ": cannot write (No such file or directory)"};
        const QString curve = m_dir.filePath("missing/curve.csv");
        QTest::newRow("train-target --curve unwritable")
            << QStringList{"train-target", m_experiment,           "--spec",  kTarget,
                           "--out",        m_dir.filePath("t.pt"), "--curve", curve}
            << QStringList{"--curve " + curve + ": cannot write (No such file or directory)"};
        const QString aFile = m_dir.filePath("a_file");
        QVERIFY(writeText(aFile, "x"));
        QTest::newRow("--out under a file")
            << QStringList{"search", m_experiment, "--out", aFile + "/out", "--quiet"}
            << QStringList{aFile + "/out: cannot create the output folder ("};

        const QString noFolder = m_dir.filePath("no_folder/states.csv");
        QTest::newRow("--states in a missing folder")
            << QStringList{"evaluate", m_experiment, "--spec", kTarget, "--states", noFolder}
            << QStringList{"--states " + noFolder + ": cannot write"};
        QTest::newRow("--states a folder")
            << QStringList{"evaluate", m_experiment, "--spec", kTarget, "--states", m_dir.path()}
            << QStringList{"--states " + m_dir.path() + ": is a folder"};

        QTest::newRow("missing policy")
            << QStringList{"evaluate", m_experiment, "--policy", m_dir.filePath("none.pt"),
                           "--spec",   kTarget}
            << QStringList{m_dir.filePath("none.pt") + ":", "cannot open"};
    }

    void badInputsExitTwoWithOneLine()
    {
        QFETCH(QStringList, args);
        QFETCH(QStringList, fragments);
        const auto r = run(args);
        QVERIFY2(r.code == 2, qPrintable(QString("exit %1: %2").arg(r.code).arg(r.err)));
        QVERIFY2(r.err.endsWith('\n') && r.err.count('\n') == 1, qPrintable(r.err));
        QVERIFY2(r.err.startsWith("ltlens-cli: "), qPrintable(r.err));
        for (const auto& f : fragments)
            QVERIFY2(r.err.contains(f), qPrintable(r.err + " lacks " + f));
        QVERIFY(r.out.isEmpty());
    }

    // The environment variable sets the limit where no --memory-limit is given.
    void memoryLimitFromTheEnvironment()
    {
        qputenv("LTLENS_MEMORY_LIMIT", "64K");
        const auto limited = run({"evaluate", m_experiment, "--spec", kTarget});
        qputenv("LTLENS_MEMORY_LIMIT", "nonsense");
        const auto bad = run({"evaluate", m_experiment, "--spec", kTarget});
        qunsetenv("LTLENS_MEMORY_LIMIT");
        QCOMPARE(limited.code, 2);
        QVERIFY2(limited.err.contains("; the memory limit is 64 KiB (set LTLENS_MEMORY_LIMIT"),
                 qPrintable(limited.err));
        QCOMPARE(bad.code, 2);
        QVERIFY2(bad.err.startsWith("ltlens-cli: LTLENS_MEMORY_LIMIT: 'nonsense' is not a size"),
                 qPrintable(bad.err));
        const auto fine =
            run({"evaluate", m_experiment, "--spec", kTarget, "--memory-limit", "1G"});
        QVERIFY2(fine.code == 0, qPrintable(fine.err));
    }

    // A target whose distributions are uniform everywhere gives every candidate the same wKL:
    // one warning line, and the evaluation still runs.
    void uniformTargetIsWarnedAbout()
    {
        const QString uniform = m_dir.filePath("uniform_target.pt");
        writePolicy(uniform, 5, 5, "torch.zeros([obs.size(0), 5])");
        const auto r = run({"evaluate", m_experiment, "--policy", uniform, "--spec", kTarget});
        QVERIFY2(r.code == 0, qPrintable(r.err));
        const QString warning = "ltlens-cli: warning: the target policy is uniform in (nearly) "
                                "every state; wKL cannot rank candidates with it\n";
        QVERIFY2(r.err.contains(warning), qPrintable(r.err));
        QCOMPARE(r.err.count("warning"), 1);
        // A trained target is not uniform.
        const auto trained = run({"evaluate", m_experiment, "--spec", kTarget});
        QVERIFY2(trained.code == 0, qPrintable(trained.err));
        QVERIFY2(!trained.err.contains("warning"), qPrintable(trained.err));
    }

    // SIGTERM during a slow set-up (large PPO networks being initialised, then training) ends
    // the process with 128 + 15. The 2 s target is measured by bench/stop_latency.sh; the bound
    // here is generous so that a loaded machine does not fail it.
    void sigtermStopsASlowPhase()
    {
        QProcess p;
        p.start(LTLENS_CLI_PATH,
                {"train-target", m_experiment, "--learner", "ppo", "--spec", kTarget, "--set",
                 "learner.ppo.hidden=[2048,2048,2048,2048]", "--set", "learner.ppo.steps=100000000",
                 "--out", m_dir.filePath("stopped.pt")});
        QVERIFY(p.waitForStarted());
        // Loading LibTorch can take longer than a second on a loaded machine: wait until main()
        // has blocked the signals, then a second into the set-up.
        QVERIFY(waitForBlockedSigterm(p.processId(), ltlens::testing::scaledMs(60000)));
        std::this_thread::sleep_for(std::chrono::seconds(1));
        QCOMPARE(p.state(), QProcess::Running);
        QCOMPARE(::kill(static_cast<pid_t>(p.processId()), SIGTERM), 0);
        const bool finished = p.waitForFinished(ltlens::testing::scaledMs(10000));
        if (!finished) {
            p.kill();
            p.waitForFinished();
        }
        QVERIFY2(finished, "still running 10 s after SIGTERM");
        QCOMPARE(p.exitStatus(), QProcess::NormalExit);
        QCOMPARE(p.exitCode(), 128 + SIGTERM);
        QVERIFY(!QFile::exists(m_dir.filePath("stopped.pt")));
    }

private:
    // True once the process's main thread blocks SIGTERM (SigBlk in /proc/PID/status).
    static bool waitForBlockedSigterm(qint64 pid, int timeoutMs)
    {
        QElapsedTimer t;
        t.start();
        while (t.elapsed() < timeoutMs) {
            QFile status(QString("/proc/%1/status").arg(pid));
            if (status.open(QIODevice::ReadOnly)) {
                for (const QByteArray& line : status.readAll().split('\n')) {
                    if (!line.startsWith("SigBlk:"))
                        continue;
                    const quint64 mask = line.mid(7).trimmed().toULongLong(nullptr, 16);
                    if (mask & (quint64(1) << (SIGTERM - 1)))
                        return true;
                }
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return false;
    }

    ltlens::logic::CanonicalKey keyOf(const json& spec) const
    {
        return ltlens::logic::canonicalKey(
            ltlens::logic::parseExplanation(spec.get<std::string>(), m_predicates));
    }

    QString writeExperiment(const QString& name, const json& ex)
    {
        const QString path = m_dir.filePath(name);
        writeText(path, QByteArray::fromStdString(ex.dump(2)));
        return path;
    }

    // A well-formed capture-the-flag policy file for observations of size 7.
    static void writeWidePolicy(const QString& path)
    {
        writePolicy(path, 7, 5, "torch.zeros([obs.size(0), 5])");
    }

    // A capture-the-flag policy file whose forward returns `logits` (TorchScript).
    static void writePolicy(const QString& path, std::int64_t obsDim, std::int64_t actionDim,
                            const std::string& logits)
    {
        torch::jit::Module m("TestPolicy");
        m.register_attribute("ltlens_env", c10::StringType::get(), std::string("ctf"));
        m.register_attribute("obs_dim", c10::IntType::get(), obsDim);
        m.register_attribute("action_kind", c10::StringType::get(), std::string("discrete"));
        m.register_attribute("action_dim", c10::IntType::get(), actionDim);
        m.register_attribute("squash", c10::BoolType::get(), false);
        m.define("def forward(self, obs: Tensor) -> Tensor:\n    return " + logits + "\n");
        m.save(path.toStdString());
    }

    QTemporaryDir m_dir;
    QString m_experiment;
    ltlens::logic::PredicateSet m_predicates;
    ltlens::logic::CanonicalKey m_targetKey;
};

QTEST_GUILESS_MAIN(TestCtfSearch)
#include "tst_ctf_search.moc"
