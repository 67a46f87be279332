// Uncertainty of RL answers: replicate summaries, Student's t tail, Welch's test and the
// plausible set (Holm-corrected), and the near-tie rule it falls back to.
#include "logic/parser.h"
#include "logic/printers.h"
#include "search/plausible_set.h"
#include "search/search_runner.h"

#include <cmath>

#include <QtTest>

using namespace ltlens;
using namespace ltlens::search;

namespace {

const std::vector<std::string> kNames{"psi_a", "psi_b", "psi_c"};
const logic::PredicateSet kPredicates = logic::PredicateSet::fromNames(kNames);

CandidateEvaluation candidate(const char* text, std::vector<double> replicates, bool passed = true)
{
    CandidateEvaluation r;
    r.canonical = logic::canonicalize(logic::parseExplanation(text, kPredicates));
    r.key = logic::canonicalKey(r.canonical);
    r.spec = logic::toReference(r.canonical, kNames);
    r.replicateWkl = replicates;
    r.replicateEntropy.assign(replicates.size(), 0.5);
    r.wkl = replicates.front(); // the kept replicate: the first, here
    r.utility = -r.wkl;
    r.passedFilter = passed;
    return r;
}

std::vector<std::string> specsOf(const PlausibleSet& set)
{
    std::vector<std::string> out;
    for (const auto& m : set.members)
        out.push_back(m.evaluation.spec);
    return out;
}

} // namespace

class TestPlausible : public QObject {
    Q_OBJECT
private slots:
    void studentTail()
    {
        // Cauchy (1 degree of freedom): P(T > 1) = 1/4 exactly.
        QVERIFY(std::abs(studentUpperTail(1.0, 1.0) - 0.25) < 1e-12);
        QCOMPARE(studentUpperTail(0.0, 7.0), 0.5);
        // Tables: t_{0.95, 10} = 1.812461, P(T_5 > 2) = 0.0509697.
        QVERIFY(std::abs(studentUpperTail(1.8124611228, 10.0) - 0.05) < 1e-8);
        QVERIFY(std::abs(studentUpperTail(2.0, 5.0) - 0.0509697) < 1e-7);
        QVERIFY(std::abs(studentUpperTail(-2.0, 5.0) - (1.0 - 0.0509697)) < 1e-7);
        // Many degrees of freedom: the normal tail.
        QVERIFY(std::abs(studentUpperTail(1.959964, 1e7) - 0.025) < 1e-6);
        // Fractional degrees of freedom (Welch's) lie between their integer neighbours.
        const double p = studentUpperTail(2.0, 4.5);
        QVERIFY(p > studentUpperTail(2.0, 5.0) && p < studentUpperTail(2.0, 4.0));
    }

    void summaries()
    {
        const auto s = replicateSummary(candidate("F(psi_a) & G(psi_b)", {0.1, 0.2, 0.3}));
        QCOMPARE(s.count, 3);
        QVERIFY(std::abs(s.mean - 0.2) < 1e-15);
        QVERIFY(std::abs(s.standardError - 0.1 / std::sqrt(3.0)) < 1e-15);
        auto one = candidate("F(psi_a) & G(psi_b)", {0.4});
        one.replicateWkl.clear();
        const auto single = replicateSummary(one);
        QCOMPARE(single.count, 1);
        QCOMPARE(single.mean, 0.4);
        QVERIFY(!single.hasSpread() && std::isnan(single.standardError));
    }

    void welch()
    {
        const auto a = replicateSummary(candidate("F(psi_a) & G(psi_b)", {1.0, 1.1, 0.9}));
        const auto far = replicateSummary(candidate("F(psi_a) & G(psi_c)", {2.0, 2.1, 1.9}));
        const auto same = replicateSummary(candidate("F(psi_b) & G(psi_c)", {1.1, 0.9, 1.0}));
        QVERIFY(welchWorseP(a, far) < 1e-3);
        QVERIFY(std::abs(welchWorseP(a, same) - 0.5) < 1e-12);
        QVERIFY(welchWorseP(far, a) > 0.999);
        // Hand computation: means 1 and 1.2, both s.e. 0.1/sqrt(3); t = 0.2 / 0.08165 = 2.449
        // with 4 degrees of freedom: P = 0.0352420 (the closed form for 4).
        const auto up = replicateSummary(candidate("F(psi_c) & G(psi_b)", {1.2, 1.3, 1.1}));
        QVERIFY(std::abs(welchWorseP(a, up) - 0.0352420) < 1e-6);
        // No spread at all: decided by the means.
        const auto flat = replicateSummary(candidate("F(psi_a) & G(psi_b)", {1.0, 1.0}));
        const auto flatUp = replicateSummary(candidate("F(psi_a) & G(psi_c)", {1.5, 1.5}));
        QCOMPARE(welchWorseP(flat, flatUp), 0.0);
        QCOMPARE(welchWorseP(flatUp, flat), 1.0);
        QCOMPARE(welchWorseP(flat, flat), 1.0);
    }

    void plausibleSetByReplicates()
    {
        const std::vector<CandidateEvaluation> all{
            candidate("F(psi_a) & G(psi_b)", {1.0, 1.1, 0.9}),
            candidate("F(psi_b) & G(psi_c)", {1.1, 0.9, 1.05}),       // overlaps: plausible
            candidate("F(psi_c) & G(psi_b)", {1.2, 1.3, 1.1}),        // p = 0.035: kept by Holm
            candidate("F(psi_a) & G(psi_c)", {2.0, 2.1, 1.9}),        // far worse
            candidate("F(psi_c) & G(psi_a)", {0.1, 0.1, 0.1}, false), // filtered out: ignored
        };
        const Answer answer = answerOf(all, 0.01);
        const PlausibleSet& set = answer.plausible;
        QCOMPARE(set.rule, PlausibleRule::Replicates);
        // Reference first (lowest mean: 1.0 vs 1.0167), then by mean.
        QCOMPARE(specsOf(set), (std::vector<std::string>{all[0].spec, all[1].spec, all[2].spec}));
        QVERIFY(std::isnan(set.members[0].p));
        QVERIFY(set.members[2].p > 0.03 && set.members[2].p < 0.04);
        // Holm: three tests; the far one (p < alpha / 3) is rejected, the next has
        // p = 0.035 > alpha / 2 and stays, and so does every later one.
        QVERIFY(!set.contains(all[3].key));
        QVERIFY(!set.contains(all[4].key));
        QCOMPARE(std::string(plausibleRuleName(set.rule)), std::string("replicates"));
        // Tested alone against the reference, the same candidate falls (one test at 0.05).
        const Answer two = answerOf({all[0], all[2]}, 0.01);
        QCOMPARE(specsOf(two.plausible), (std::vector<std::string>{all[0].spec}));
    }

    // The paper's rule answers the lowest kept wKL; a race answers the lowest mean, which is
    // then the plausible set's reference; the evaluations are reported as they are.
    void aRaceAnswersByTheReplicateMean()
    {
        const std::vector<CandidateEvaluation> all{
            candidate("F(psi_a) & G(psi_b)", {0.8, 2.6, 2.6}), // lowest kept, mean 2.0
            candidate("F(psi_b) & G(psi_c)", {1.3, 1.1, 1.2}), // lowest mean, 1.2
            candidate("F(psi_c) & G(psi_b)", {1.6, 1.5, 1.4}),
        };
        const Answer kept = answerOf(all, 0.01);
        QCOMPARE(kept.best->spec, all[0].spec);
        const Answer byMean = answerOf(all, 0.01, AnswerScore::ReplicateMean);
        QCOMPARE(byMean.best->spec, all[1].spec);
        QCOMPARE(byMean.best->wkl, 1.3); // its kept wKL, as evaluated
        QCOMPARE(byMean.plausible.members.front().evaluation.spec, all[1].spec);
        QCOMPARE(kept.plausible.members.front().evaluation.spec, all[1].spec);
        QCOMPARE(int(byMean.twins.size()), 1);
        QCOMPARE(byMean.nearTies.front().spec, all[1].spec);
    }

    void oneReplicateFallsBackToNearTies()
    {
        auto a = candidate("F(psi_a) & G(psi_b)", {1.0, 1.1, 0.9});
        auto b = candidate("F(psi_b) & G(psi_c)", {1.005});
        b.replicateWkl.clear();
        b.replicateEntropy.clear();
        auto c = candidate("F(psi_c) & G(psi_b)", {1.5});
        c.replicateWkl.clear();
        c.replicateEntropy.clear();
        const Answer answer = answerOf({a, b, c}, 0.01);
        QCOMPARE(answer.plausible.rule, PlausibleRule::NearTies);
        QCOMPARE(specsOf(answer.plausible), (std::vector<std::string>{a.spec, b.spec}));
        QCOMPARE(std::string(plausibleRuleName(answer.plausible.rule)), std::string("near-ties"));
    }
};

QTEST_APPLESS_MAIN(TestPlausible)
#include "tst_plausible.moc"
