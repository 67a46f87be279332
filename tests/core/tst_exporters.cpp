// The run exporters on a small hand-built run: results.json, the CSV files and the tables.
#include "logic/parser.h"
#include "logic/printers.h"
#include "search/search_runner.h"
#include "store/results_reader.h"
#include "store/run_result.h"
#include "store/states_csv.h"
#include "util/errors.h"

#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include <sys/resource.h>

using namespace ltlens;
using namespace ltlens::logic;
using namespace ltlens::search;
using nlohmann::json;

namespace {

const std::vector<std::string> kNames{"psi_a", "psi_b", "psi_c"};
const PredicateSet kPredicates = PredicateSet::fromNames(kNames);

CandidateEvaluation evaluation(const char* text, double wkl, double ret, bool passed,
                               double seconds)
{
    CandidateEvaluation r;
    r.canonical = canonicalize(parseExplanation(text, kPredicates));
    r.key = canonicalKey(r.canonical);
    r.spec = toReference(r.canonical, kNames);
    r.wkl = wkl;
    r.utility = -wkl;
    r.expectedReturn = ret;
    r.goalProbability = ret;
    r.passedFilter = passed;
    r.entropy = 0.1 + wkl;
    r.evaluatedStates = 1000;
    r.sweeps = 42;
    r.seconds = seconds;
    r.learner = "soft-vi";
    return r;
}

struct Fixture {
    store::RunResult run;
    CandidateEvaluation target, other, filtered;
};

// Two searches: search 1 ends at `other` (wKL 3.1e-3), search 2 at the target (wKL 8e-8).
Fixture makeRun()
{
    Fixture f;
    f.target = evaluation("F(psi_a & !psi_b) & G(psi_c)", 8.0e-8, 0.9, true, 0.25);
    f.other = evaluation("F(psi_c) & G(!psi_a | psi_b)", 3.1e-3, 0.5, true, 0.5);
    f.filtered = evaluation("F(psi_b) & G(psi_a & psi_c)", 0.25, 0.01, false, 0.125);
    f.filtered.spec = "F(psi_b) & G(psi_a, \"psi_c\")"; // to exercise CSV quoting

    auto& run = f.run;
    run.command = "search";
    run.experiment = {{"name", "unit"}, {"search", {{"starts", 2}}}};
    run.predicateNames = kNames;
    run.spaceStrings = 120;
    run.spaceClasses = 100;
    // A non-canonical spelling of the target: the exports print its canonical form.
    run.targetSpec = parseExplanation("G(psi_c) & F(!psi_b & psi_a)", kPredicates);
    run.targetDescription = "trained for the target";

    SearchTrace s1;
    s1.start = 0;
    s1.startNode = f.filtered.canonical;
    s1.steps.push_back(
        {1, StepKind::Neighbourhood, f.filtered.canonical, {f.filtered.key, f.other.key}});
    s1.path = {f.filtered.canonical, f.other.canonical};
    s1.final = f.other.canonical;
    s1.best = f.other.key;
    s1.bestUtility = f.other.utility;
    s1.evaluated = 2;
    s1.iterations = 2;

    SearchTrace s2;
    s2.start = 1;
    s2.startNode = f.other.canonical;
    s2.steps.push_back(
        {1, StepKind::Neighbourhood, f.other.canonical, {f.other.key, f.target.key}});
    s2.steps.push_back({2, StepKind::Expansion, f.target.canonical, {f.filtered.key}});
    s2.path = {f.other.canonical, f.target.canonical};
    s2.final = f.target.canonical;
    s2.best = f.target.key;
    s2.bestUtility = f.target.utility;
    s2.evaluated = 3;
    s2.iterations = 2;

    run.searches = {s1, s2};
    run.evaluations = {f.target, f.other, f.filtered};
    run.answer = answerOf(run.evaluations, 0.01);
    run.wallSeconds = 1.5;
    run.threads = 2;
    return f;
}

std::vector<std::string> lines(const std::string& text)
{
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        out.push_back(line);
    return out;
}

std::string readFile(const QString& path)
{
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return f.readAll().toStdString();
}

bool contains(const std::string& haystack, const std::string& needle)
{
    return haystack.find(needle) != std::string::npos;
}

void checkCandidateJson(const json& j, const CandidateEvaluation& e)
{
    QCOMPARE(j.at("spec").get<std::string>(), e.spec);
    QCOMPARE(j.at("canonical").get<std::string>(), e.key.toHex());
    QCOMPARE(j.at("wkl").get<double>(), e.wkl);
    QCOMPARE(j.at("utility").get<double>(), e.utility);
    QCOMPARE(j.at("return").get<double>(), e.expectedReturn);
    QCOMPARE(j.at("entropy").get<double>(), e.entropy);
    QCOMPARE(j.at("passed_filter").get<bool>(), e.passedFilter);
    QCOMPARE(j.at("seconds").get<double>(), e.seconds);
}

} // namespace

class TestExporters : public QObject {
    Q_OBJECT
private slots:
    void resultsJson()
    {
        const Fixture f = makeRun();
        const json j = store::toResultsJson(f.run);
        QCOMPARE(j.at("command").get<std::string>(), std::string("search"));
        QVERIFY(j.at("experiment") == f.run.experiment);
        QCOMPARE(j.at("space").at("strings").get<int>(), 120);
        QCOMPARE(j.at("space").at("classes").get<int>(), 100);
        QCOMPARE(j.at("target_spec").get<std::string>(), f.target.spec);
        QVERIFY(j.at("predicates") == json(kNames));

        const json& best = j.at("best");
        QCOMPARE(best.at("spec").get<std::string>(), f.target.spec);
        QCOMPARE(best.at("canonical").get<std::string>(), f.target.key.toHex());
        QCOMPARE(best.at("utility").get<double>(), -8.0e-8);
        QCOMPARE(best.at("wkl").get<double>(), 8.0e-8);
        QVERIFY(best.at("is_target").get<bool>());
        QCOMPARE(int(j.at("near_ties").size()), 1);

        const json& searches = j.at("searches");
        QCOMPARE(int(searches.size()), 2);
        const json& s1 = searches[0];
        QCOMPARE(s1.at("start").get<int>(), 1); // 1-based
        QCOMPARE(s1.at("best").get<std::string>(), f.other.spec);
        QCOMPARE(s1.at("canonical").get<std::string>(), f.other.key.toHex());
        QCOMPARE(s1.at("utility").get<double>(), f.other.utility);
        QCOMPARE(s1.at("wkl").get<double>(), 3.1e-3);
        QVERIFY(!s1.at("is_target").get<bool>());
        QCOMPARE(s1.at("evaluated").get<int>(), 2);
        QCOMPARE(s1.at("evaluated_percent").get<double>(), 2.0);
        QCOMPARE(int(s1.at("path").size()), 2);
        const json& step = s1.at("steps")[0];
        QCOMPARE(step.at("node").get<std::string>(), toReference(f.filtered.canonical, kNames));
        QCOMPARE(step.at("kind").get<std::string>(), std::string("neighbourhood"));
        QCOMPARE(step.at("iteration").get<int>(), 1);
        const json& cands = step.at("candidates");
        QCOMPARE(int(cands.size()), 2);
        QCOMPARE(cands[0].at("spec").get<std::string>(), f.filtered.spec);
        QCOMPARE(cands[0].at("wkl").get<double>(), 0.25);
        QCOMPARE(cands[0].at("return").get<double>(), 0.01);
        QVERIFY(!cands[0].at("passed_filter").get<bool>());
        QVERIFY(cands[1].at("passed_filter").get<bool>());
        const json& s2 = searches[1];
        QCOMPARE(s2.at("start").get<int>(), 2);
        QCOMPARE(s2.at("best").get<std::string>(), f.target.spec);
        QVERIFY(s2.at("is_target").get<bool>());
        QCOMPARE(s2.at("evaluated_percent").get<double>(), 3.0);
        QCOMPARE(s2.at("steps")[1].at("kind").get<std::string>(), std::string("expansion"));
        QCOMPARE(s2.at("final").get<std::string>(), f.target.spec);

        const json& evals = j.at("evaluations");
        QCOMPARE(int(evals.size()), 3);
        checkCandidateJson(evals[0], f.target);
        checkCandidateJson(evals[1], f.other);
        checkCandidateJson(evals[2], f.filtered);

        QCOMPARE(j.at("timing").at("wall_seconds").get<double>(), 1.5);
        QCOMPARE(j.at("timing").at("threads").get<int>(), 2);
        QVERIFY(!j.contains("landscape"));

        // No answer and no target: nulls, not missing fields.
        store::RunResult empty = f.run;
        empty.answer = {};
        empty.targetSpec.reset();
        empty.searches[0].best.reset();
        const json e = store::toResultsJson(empty);
        QVERIFY(e.at("best").is_null());
        QVERIFY(e.at("target_spec").is_null());
        QVERIFY(e.at("searches")[0].at("best").is_null());
    }

    void evaluationsCsv()
    {
        const Fixture f = makeRun();
        const auto rows = lines(store::evaluationsCsv(f.run));
        QCOMPARE(int(rows.size()), 4);
        QCOMPARE(
            rows[0],
            std::string(
                "rank,spec,canonical,wkl,utility,return,goal_probability,trap_probability,"
                "mean_length,entropy,passed_filter,evaluated_states,sweeps,seconds,is_target,"
                "target_satisfaction,uniform_satisfaction,fidelity_episodes,replicates,mean_wkl,"
                "wkl_se,plausible"));
        QVERIFY(rows[1].rfind("1," + f.target.spec + "," + f.target.key.toHex() + ",8e-08,", 0) ==
                0);
        QVERIFY(contains(rows[1], ",true,1000,42,0.25,true,,"));
        QVERIFY(rows[2].rfind("2," + f.other.spec + ",", 0) == 0);
        // One training each: the near-tie rule, and only the target is within 1% of the best.
        QVERIFY2(rows[1].ends_with(",true,,,0,1,,,true"), rows[1].c_str());
        QVERIFY2(rows[2].ends_with(",false,,,0,1,,,false"), rows[2].c_str());
        // The comma and the quotes are quoted, so the row still has 22 fields.
        QVERIFY2(rows[3].rfind("3,\"F(psi_b) & G(psi_a, \"\"psi_c\"\")\",", 0) == 0,
                 rows[3].c_str());
        QVERIFY(contains(rows[3], ",false,1000,42,0.125,false,,"));

        const auto searchRows = lines(store::searchesCsv(f.run));
        QCOMPARE(int(searchRows.size()), 3);
        QCOMPARE(
            searchRows[0],
            std::string(
                "search,start_spec,best,wkl,evaluated,evaluated_percent,iterations,is_target"));
        QVERIFY(searchRows[1].rfind("1,", 0) == 0 && contains(searchRows[1], f.other.spec));
        QVERIFY(searchRows[2].rfind("2,", 0) == 0 && contains(searchRows[2], ",3,3,2,true"));
    }

    void markdownTable()
    {
        const Fixture f = makeRun();
        const auto rows = lines(store::tableMarkdown(f.run));
        QCOMPARE(int(rows.size()), 4); // header, rule, two searches
        QVERIFY(contains(rows[0], "Search") && contains(rows[0], "wKL"));
        // Sorted by wKL: the target's search (the second one) comes first, in bold.
        const std::string targetUnicode = toUnicode(f.target.canonical, kNames);
        QVERIFY2(contains(rows[2], "**" + targetUnicode + "**"), rows[2].c_str());
        QVERIFY(contains(rows[2], "**8.00e-08**"));
        QVERIFY(contains(rows[2], "**3.00**"));
        QVERIFY2(contains(rows[3], toUnicode(f.other.canonical, kNames)), rows[3].c_str());
        QVERIFY(contains(rows[3], "3.10e-03"));
        QVERIFY(contains(rows[3], "2.00"));
        QVERIFY(!contains(rows[3], "**"));

        // Exhaustive runs rank the evaluations; the target row is bold.
        store::RunResult exhaustive = f.run;
        exhaustive.searches.clear();
        const auto ranked = lines(store::tableMarkdown(exhaustive));
        QCOMPARE(int(ranked.size()), 5);
        QVERIFY(contains(ranked[0], "Rank"));
        QVERIFY(contains(ranked[2], "**" + targetUnicode + "**"));
        QVERIFY(!contains(ranked[3], "**") && contains(ranked[3], "passed"));
        QVERIFY(contains(ranked[4], "filtered out"));
        QCOMPARE(int(lines(store::tableMarkdown(exhaustive, 2)).size()), 4);
    }

    void latexTable()
    {
        const Fixture f = makeRun();
        const std::string tex = store::tableLatex(f.run);
        QVERIFY(contains(tex, "\\begin{tabular}") && contains(tex, "\\end{tabular}"));
        const auto rows = lines(tex);
        std::vector<std::string> data;
        for (const auto& r : rows)
            if (contains(r, " & ") && !contains(r, "Search"))
                data.push_back(r);
        QCOMPARE(int(data.size()), 2);
        const std::string targetLatex = toLatex(f.target.canonical, kNames);
        QVERIFY2(contains(data[0], "\\textbf{1}"), data[0].c_str());
        QVERIFY(contains(data[0], "\\pmb{" + targetLatex + "}"));
        QVERIFY(contains(data[0], "$\\mathbf{8.00\\times10^{-8}}$"));
        QVERIFY(contains(data[0], "\\textbf{3.00}"));
        QVERIFY(!contains(data[1], "\\textbf") && !contains(data[1], "\\pmb"));
        QVERIFY(contains(data[1], "$3.10\\times10^{-3}$"));
    }

    // Replicates on every candidate: mean +- s.e. and the plausible set in every export.
    void replicateStatisticsInTheExports()
    {
        Fixture f = makeRun();
        for (auto& e : f.run.evaluations) {
            e.replicateWkl = {e.wkl, e.wkl * 1.2, e.wkl * 0.8};
            e.replicateEntropy = {0.5, 0.5, 0.5};
        }
        // The other candidate's replicates overlap the target's: both plausible.
        f.run.evaluations[1].replicateWkl = {3.1e-3, 1e-8, 5e-9};
        f.run.answer = answerOf(f.run.evaluations, 0.01);
        QCOMPARE(f.run.answer.plausible.rule, PlausibleRule::Replicates);
        QCOMPARE(int(f.run.answer.plausible.members.size()), 2);

        const json j = store::toResultsJson(f.run);
        QCOMPARE(j.at("plausible").at("rule"), json("replicates"));
        QCOMPARE(j.at("plausible").at("alpha"), json(0.05));
        const json& first = j.at("plausible").at("members").at(0);
        QCOMPARE(first.at("spec"), json(f.target.spec));
        QCOMPARE(first.at("replicates"), json(3));
        QVERIFY(std::abs(first.at("mean_wkl").get<double>() - 8.0e-8) < 1e-20);
        QVERIFY(first.at("wkl_se").get<double>() > 0.0 && !first.contains("p"));
        QVERIFY(j.at("plausible").at("members").at(1).at("p").get<double>() > 0.05);
        QVERIFY(j.at("best").contains("mean_wkl") && j.at("best").contains("wkl_se"));

        const auto rows = lines(store::evaluationsCsv(f.run));
        QVERIFY2(rows[1].ends_with(",true"), rows[1].c_str());
        QVERIFY(contains(rows[1], ",0,3,8e-08,"));
        QVERIFY2(rows[2].ends_with(",true"), rows[2].c_str());
        QVERIFY2(rows[3].ends_with(",false"), rows[3].c_str());

        const auto md = lines(store::tableMarkdown(f.run));
        QVERIFY2(contains(md[0], "Mean wKL ± s.e. (replicates) | Plausible |"), md[0].c_str());
        QVERIFY2(contains(md[2], "8.00e-08 ± 9.2e-09 (3) | yes |"), md[2].c_str());
        const std::string tex = store::tableLatex(f.run);
        QVERIFY(contains(tex, "\\begin{tabular}{c|lcccc}"));
        QVERIFY2(contains(tex, "$8.00\\times10^{-8}$ $\\pm$ $9.2\\times10^{-9}$ (3) & yes"),
                 tex.c_str());

        // A race lists its candidates as it chooses its answer: by the replicates' mean.
        Fixture race = makeRun();
        race.run.searches.clear();
        race.run.experiment["search"] = {{"strategy", "racing"}};
        race.run.evaluations[0].replicateWkl = {8.0e-8, 4e-3, 4e-3}; // lowest kept, mean 2.7e-3
        race.run.evaluations[1].replicateWkl = {3.1e-3, 1e-3, 1e-3}; // mean 1.7e-3
        race.run.evaluations[0].replicateEntropy =
            race.run.evaluations[1].replicateEntropy = {0.5, 0.5, 0.5};
        race.run.answer = answerOf(race.run.evaluations, 0.01, AnswerScore::ReplicateMean);
        const auto raced = lines(store::evaluationsCsv(race.run));
        QVERIFY2(contains(raced[1], "1," + race.other.spec), raced[1].c_str());
        QVERIFY2(contains(raced[2], "2," + race.target.spec), raced[2].c_str());
        QVERIFY2(contains(lines(store::tableMarkdown(race.run))[2], "| 1 | ") &&
                     contains(lines(store::tableMarkdown(race.run))[2],
                              logic::toUnicode(race.other.canonical, kNames)),
                 store::tableMarkdown(race.run).c_str());
        QVERIFY(store::tableLatex(race.run).find(logic::toLatex(race.other.canonical, kNames)) <
                store::tableLatex(race.run).find(logic::toLatex(race.target.canonical, kNames)));

        // One training per candidate (as makeRun has): the paper's layout, no extra columns.
        const Fixture plain = makeRun();
        QVERIFY(!contains(store::tableMarkdown(plain.run), "Plausible"));
        QCOMPARE(store::toResultsJson(plain.run).at("plausible").at("rule"), json("near-ties"));
    }

    void numberFormats()
    {
        QCOMPARE(store::latexScientific(8.0e-8), std::string("$8.00\\times10^{-8}$"));
        QCOMPARE(store::scientific(8.0e-8), std::string("8.00e-08"));
        QCOMPARE(store::latexScientific(0.0), std::string("$0.00$"));
        QCOMPARE(store::latexScientific(1.5), std::string("$1.50$"));
        QCOMPARE(store::latexScientific(12300.0), std::string("$1.23\\times10^{4}$"));
        QCOMPARE(store::latexScientific(-2.5e-3), std::string("$-2.50\\times10^{-3}$"));
        QCOMPARE(store::latexScientific(1.0e-8), std::string("$1.00\\times10^{-8}$"));
        QCOMPARE(store::latexScientific(8.0e-8, 1), std::string("$8.0\\times10^{-8}$"));
        // Rounding may carry into the exponent, as it does for scientific().
        QCOMPARE(store::scientific(9.999e-3), std::string("1.00e-02"));
        QCOMPARE(store::latexScientific(9.999e-3), std::string("$1.00\\times10^{-2}$"));
        QCOMPARE(store::latexScientific(0.99999), std::string("$1.00$"));
        // Both formats agree on mantissa and exponent.
        for (double v : {3.14159e-12, 9.9951e-5, 0.5, 7.0, 99.999, 123456.0, 2.0e-300}) {
            const std::string sci = store::scientific(v);
            const auto e = sci.find('e');
            const std::string mantissa = sci.substr(0, e);
            const int exponent = std::stoi(sci.substr(e + 1));
            const std::string expected =
                exponent == 0 ? "$" + mantissa + "$"
                              : "$" + mantissa + "\\times10^{" + std::to_string(exponent) + "}$";
            QCOMPARE(store::latexScientific(v), expected);
        }
    }

    void writeRunFilesWritesFiveFiles()
    {
        const Fixture f = makeRun();
        QTemporaryDir tmp;
        QVERIFY(tmp.isValid());
        const QString dir = tmp.filePath("out/nested"); // created as needed
        store::writeRunFiles(f.run, dir.toStdString());
        const QStringList names{"results.json", "evaluations.csv", "searches.csv", "table.md",
                                "table.tex"};
        QCOMPARE(QDir(dir).entryList(QDir::Files).size(), names.size());
        for (const auto& n : names)
            QVERIFY2(QFile::exists(dir + "/" + n), qPrintable(n));
        const json written = json::parse(readFile(dir + "/results.json"));
        QVERIFY(written == store::toResultsJson(f.run));
        QCOMPARE(readFile(dir + "/evaluations.csv"), store::evaluationsCsv(f.run));
        QCOMPARE(readFile(dir + "/searches.csv"), store::searchesCsv(f.run));
        QCOMPARE(readFile(dir + "/table.md"), store::tableMarkdown(f.run));
        QCOMPARE(readFile(dir + "/table.tex"), store::tableLatex(f.run));
        // Writing again overwrites.
        store::writeRunFiles(f.run, dir.toStdString());
        QVERIFY(json::parse(readFile(dir + "/results.json")) == written);

        // A folder under a regular file cannot be created.
        const QString file = tmp.filePath("plain.txt");
        {
            QFile plain(file);
            QVERIFY(plain.open(QIODevice::WriteOnly));
            plain.write("x");
        }
        const std::string bad = (file + "/sub").toStdString();
        try {
            store::writeRunFiles(f.run, bad);
            QFAIL("no InputError");
        } catch (const InputError& e) {
            QVERIFY2(contains(e.what(), bad), e.what());
        }

        // An output file that cannot be written (here a folder stands in its place).
        const QString blocked = tmp.filePath("blocked");
        QVERIFY(QDir().mkpath(blocked + "/table.md"));
        try {
            store::writeRunFiles(f.run, blocked.toStdString());
            QFAIL("no InputError");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()), blocked + "/table.md: cannot write (Is a directory)");
        }
        QCOMPARE(QDir(blocked).entryList(QDir::Files | QDir::Hidden).size(), 0);
    }

    // A write the operating system refuses part way (a file-size limit, as a full disk would):
    // one line naming the file, the previous files byte for byte, no temporary file left.
    void aFailedWriteKeepsThePreviousFiles()
    {
        const Fixture f = makeRun();
        QTemporaryDir tmp;
        QVERIFY(tmp.isValid());
        const QString dir = tmp.path();
        store::writeRunFiles(f.run, dir.toStdString());
        store::RunResult newer = f.run;
        newer.targetDescription = std::string(4000, 'x');
        const QStringList names{"results.json", "evaluations.csv", "searches.csv", "table.md",
                                "table.tex"};
        std::map<QString, std::string> before;
        for (const auto& n : names)
            before[n] = readFile(dir + "/" + n);
        const size_t oldSize = before["results.json"].size();
        QVERIFY(store::toResultsJson(newer).dump(2).size() > oldSize + 3000);

        // Above the old results.json, below the new one: only the new one cannot be written.
        rlimit saved{};
        QCOMPARE(getrlimit(RLIMIT_FSIZE, &saved), 0);
        const auto previous = std::signal(SIGXFSZ, SIG_IGN);
        rlimit limit = saved;
        limit.rlim_cur = static_cast<rlim_t>(oldSize + 1000);
        QCOMPARE(setrlimit(RLIMIT_FSIZE, &limit), 0);
        QString message;
        try {
            store::writeRunFiles(newer, dir.toStdString());
        } catch (const InputError& e) {
            message = e.what();
        }
        setrlimit(RLIMIT_FSIZE, &saved);
        std::signal(SIGXFSZ, previous);
        QCOMPARE(message, dir + "/results.json: cannot write (File too large)");
        for (const auto& n : names)
            QVERIFY2(readFile(dir + "/" + n) == before[n], qPrintable(n));
        QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden).size(), names.size());
    }

    // A breakdown as CSV: rows by contribution, ties by state, captions quoted, a column per
    // predicate and per distribution entry; a short distribution row leaves its cells empty.
    void statesCsv()
    {
        StateBreakdown b;
        b.states = {7, 3, 5};
        b.weight = {0.25, 0.5, 0.25};
        b.kl = {2.0, 0.5, 1.0};
        b.contribution = {0.5, 0.25, 0.25};
        b.targetProbabilities = {{0.1, -1.0}, {0.2, -2.0}, {0.3}};
        b.candidateProbabilities = {{1.5, -0.5}, {2.5, -1.5}, {3.5, -2.5}};
        StateCaptions captions;
        captions.describe = [](int s) {
            return s == 3 ? std::string("x=1, \"near\"") : "s" + std::to_string(s);
        };
        captions.robustness = [](int s, int i) { return s + 0.125 * i; };
        captions.distributionEntries = {"mean a", "log_std a"};
        const std::string expected =
            "rank,state,caption,weight,kl,contribution,rho psi_a,rho psi_b,rho psi_c,"
            "target mean a,target log_std a,candidate mean a,candidate log_std a\n"
            "1,7,s7,0.25,2,0.5,7,7.125,7.25,0.1,-1,1.5,-0.5\n"
            "2,3,\"x=1, \"\"near\"\"\",0.5,0.5,0.25,3,3.125,3.25,0.2,-2,2.5,-1.5\n"
            "3,5,s5,0.25,1,0.25,5,5.125,5.25,0.3,,3.5,-2.5\n";
        QCOMPARE(store::statesCsv(b, captions, kNames), expected);

        QTemporaryDir tmp;
        QVERIFY(tmp.isValid());
        const QString file = tmp.filePath("states.csv");
        store::writeStatesCsv(b, captions, kNames, file.toStdString());
        QCOMPARE(readFile(file), expected);
        const std::string bad = tmp.filePath("missing/states.csv").toStdString();
        try {
            store::writeStatesCsv(b, captions, kNames, bad);
            QFAIL("no InputError");
        } catch (const InputError& e) {
            QCOMPARE(std::string(e.what()), bad + ": cannot write (No such file or directory)");
        }
    }

    // readResultsJson gives back what writeRunFiles wrote, and refuses bad files with one line.
    void resultsJsonReadsBack()
    {
        Fixture f = makeRun();
        for (auto& e : f.run.evaluations) // the fixture's CSV-quoting spec is not a formula
            e.spec = logic::toReference(e.canonical, f.run.predicateNames);
        f.run.experimentFile = "/data/experiments/unit.json";
        QTemporaryDir tmp;
        store::writeRunFiles(f.run, tmp.path().toStdString());
        const QString file = tmp.filePath("results.json");
        QVERIFY(store::isResultsFile(file.toStdString()));
        store::RunResult back;
        try {
            back = store::readResultsJson(file.toStdString());
        } catch (const std::exception& e) {
            QFAIL(e.what());
        }
        const json original = store::toResultsJson(f.run);
        const json again = store::toResultsJson(back);
        for (const char* part : {"evaluations", "searches", "predicates", "space", "target_spec",
                                 "command", "experiment_file"})
            QVERIFY2(again.at(part) == original.at(part), part);
        QCOMPARE(back.experimentFile, std::string("/data/experiments/unit.json"));

        auto errorOf = [&](const std::string& text) -> QString {
            const QString bad = tmp.filePath("bad.json");
            std::ofstream(bad.toStdString(), std::ios::trunc) << text;
            if (text.find("ltlens_results") == std::string::npos)
                return "";
            try {
                store::readResultsJson(bad.toStdString());
                return "no error";
            } catch (const InputError& e) {
                return e.what();
            }
        };
        json j = store::toResultsJson(f.run);
        json noCommand = j;
        noCommand.erase("command");
        QVERIFY2(errorOf(noCommand.dump()).endsWith("bad.json: command: missing"),
                 qPrintable(errorOf(noCommand.dump())));
        json noSpace = j;
        noSpace.erase("space");
        QVERIFY(errorOf(noSpace.dump()).endsWith("bad.json: space: missing"));
        json wrongWkl = j;
        wrongWkl["evaluations"][0]["wkl"] = "small";
        QVERIFY2(errorOf(wrongWkl.dump()).contains("evaluations[0].wkl: wrong type"),
                 qPrintable(errorOf(wrongWkl.dump())));
        // A number beyond double's range (what the experiment fuzzer found) is bad input too.
        const std::string overflow =
            R"({"ltlens_results": 1, "command": "search", "x": 4583e8424})";
        QVERIFY(errorOf(overflow).contains("invalid JSON"));
        QVERIFY(!store::isResultsFile(tmp.filePath("bad.json").toStdString()));

        json badSpec = j;
        badSpec["target_spec"] = "F(psi_nope) & G(psi_nope)";
        QVERIFY2(errorOf(badSpec.dump())
                     .contains("bad.json: target_spec: column 3: unknown "
                               "predicate 'psi_nope'"),
                 qPrintable(errorOf(badSpec.dump())));
        json noEvaluations = j;
        noEvaluations["evaluations"] = json::object();
        QVERIFY(
            errorOf(noEvaluations.dump()).endsWith("bad.json: evaluations: missing or not a list"));

        const auto readError = [](const QString& path) -> QString {
            try {
                store::readResultsJson(path.toStdString());
                return "no error";
            } catch (const InputError& e) {
                return e.what();
            }
        };
        const QString missing = tmp.filePath("missing.json");
        QCOMPARE(readError(missing), missing + ": cannot open the file");
        const QString experimentFile = tmp.filePath("experiment.json");
        std::ofstream(experimentFile.toStdString(), std::ios::trunc) << R"({"name": "x"})";
        QCOMPARE(readError(experimentFile),
                 experimentFile + ": not an ltlens results file (no 'ltlens_results' field)");
        QVERIFY(!store::isResultsFile(experimentFile.toStdString()));
    }
};

QTEST_APPLESS_MAIN(TestExporters)
#include "tst_exporters.moc"
