// The inspector's numbers: an evaluated candidate shows its figures, an RL candidate trained
// several times shows every replicate's wKL with the kept one in bold, and an unevaluated one
// says so; one with no evaluation states says that instead of a wKL.
#include "inspector_widget.h"
#include "logic/parser.h"

#include <QLabel>
#include <QtTest>

using namespace ltlens;

namespace {

const std::vector<std::string> kNames{"p0", "p1", "p2"};

// The label that holds the numbers table (the only one that names wKL).
QString numbersText(const widgets::InspectorWidget& w)
{
    for (const QLabel* l : w.findChildren<QLabel*>())
        if (l->text().contains("wKL") || l->text().contains("not evaluated"))
            return l->text();
    return {};
}

} // namespace

class TstInspectorWidget : public QObject {
    Q_OBJECT

private slots:
    void replicatesAreShownWithTheKeptOneInBold()
    {
        const auto predicates = logic::PredicateSet::fromNames(kNames);
        const auto e = logic::canonicalize(logic::parseExplanation("F(p0) & G(!p1)", predicates));
        search::CandidateEvaluation eval;
        eval.canonical = e;
        eval.key = logic::canonicalKey(e);
        eval.wkl = 0.1;
        eval.utility = -0.1;
        eval.learner = "ppo";
        eval.replicateWkl = {0.3, 0.1, 0.2};
        eval.replicateEntropy = {0.5, 0.4, 0.45};
        eval.keptReplicate = 1;
        std::optional<search::CandidateEvaluation> known = eval;
        widgets::InspectorWidget w;
        w.setContext(
            predicates, logic::SpaceOptions{3, true, false},
            [&](const logic::CanonicalKey& k) { return k == eval.key ? known : std::nullopt; });
        w.showCandidate(e, 1);
        QString text = numbersText(w);
        QVERIFY2(text.contains("replicates"), qPrintable(text));
        QVERIFY2(text.contains("3.000e-01, <b>1.000e-01</b>, 2.000e-01"), qPrintable(text));

        // One training: no replicates row.
        known->replicateWkl.clear();
        known->replicateEntropy.clear();
        known->keptReplicate = 0;
        w.refresh(1);
        text = numbersText(w);
        QVERIFY2(text.contains("1.000e-01") && !text.contains("replicates"), qPrintable(text));

        // No evaluation state: no wKL to print, whatever its stand-in value.
        known->wkl = search::kNoStatesWkl;
        known->passedFilter = false;
        w.refresh(0);
        text = numbersText(w);
        QVERIFY2(text.contains("no states") && !text.contains("9.990e+02"), qPrintable(text));

        known.reset();
        w.refresh(0);
        QVERIFY2(numbersText(w).contains("not evaluated"), qPrintable(numbersText(w)));
    }
};

QTEST_MAIN(TstInspectorWidget)
#include "tst_inspector_widget.moc"
