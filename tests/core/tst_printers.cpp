#include "logic/parser.h"
#include "logic/printers.h"

#include <QtTest>

using namespace ltlens::logic;

namespace {
PredicateSet ctf()
{
    return PredicateSet({{"psi_ba_ra", "d_ba_ra", 1.5, ""},
                         {"psi_ba_rf", "d_ba_rf", 1.0, "the blue agent is at the red flag"},
                         {"psi_ba_bt", "d_ba_bt", 1.0, ""},
                         {"psi_ra_bf", "d_ra_bf", 1.0, ""}});
}
} // namespace

class TestPrinters : public QObject {
    Q_OBJECT
private slots:
    void target()
    {
        const PredicateSet p = ctf();
        const auto e = parseExplanation("F((psi_ba_rf)&(!psi_ra_bf)) & G(!psi_ba_ra|psi_ba_bt)", p);
        const auto c = canonicalize(e);
        QCOMPARE(QString::fromStdString(toReference(c, p.names())),
                 QString("F(psi_ba_rf&!psi_ra_bf) & G(!psi_ba_ra|psi_ba_bt)"));
        QCOMPARE(QString::fromStdString(toUnicode(c, p.names())),
                 QString::fromUtf8("◇(ψ_ba_rf ∧ ¬ψ_ra_bf) ∧ □(¬ψ_ba_ra ∨ ψ_ba_bt)"));
        QCOMPARE(QString::fromStdString(toLatex(c, p.names())),
                 QString("\\mathcal{F}(\\psi_{\\mathrm{ba,rf}} \\wedge \\neg \\psi_{\\mathrm{ra,bf}}) \\wedge "
                         "\\mathcal{G}(\\neg \\psi_{\\mathrm{ba,ra}} \\vee \\psi_{\\mathrm{ba,bt}})"));
        QCOMPARE(QString::fromStdString(toEnglish(c, p)),
                 QString("Eventually, the blue agent is at the red flag and psi_ra_bf does not hold. "
                         "Globally, either psi_ba_ra does not hold or psi_ba_bt holds."));
    }

    void twoClauseParts()
    {
        const PredicateSet p = ctf();
        const auto e = parseExplanation("F(psi_ba_rf) & G((!psi_ba_bt & !psi_ra_bf) | !psi_ba_ra)", p);
        QCOMPARE(QString::fromStdString(toReference(e, p.names())),
                 QString("F(psi_ba_rf) & G((!psi_ba_bt&!psi_ra_bf)|(!psi_ba_ra))"));
        QCOMPARE(QString::fromStdString(toUnicode(e, p.names())),
                 QString::fromUtf8("◇(ψ_ba_rf) ∧ □((¬ψ_ba_bt ∧ ¬ψ_ra_bf) ∨ ¬ψ_ba_ra)"));
        QCOMPARE(QString::fromStdString(toEnglish(e, p)),
                 QString("Eventually, the blue agent is at the red flag. Globally, both psi_ba_bt does not "
                         "hold and psi_ra_bf does not hold, or psi_ba_ra does not hold."));
        // Canonical order puts the clause with the lowest predicate first.
        QCOMPARE(QString::fromStdString(canonicalString(e, p.names())),
                 QString("F(psi_ba_rf) & G((!psi_ba_ra)|(!psi_ba_bt&!psi_ra_bf))"));
    }

    void latexEscapesPlainNames()
    {
        const auto p = PredicateSet::fromNames({"near_goal", "hit"});
        const auto e = parseExplanation("F(near_goal) & G(!hit)", p);
        QCOMPARE(QString::fromStdString(toLatex(e, p.names())),
                 QString("\\mathcal{F}(\\mathit{near\\_goal}) \\wedge \\mathcal{G}(\\neg \\mathit{hit})"));
    }

    void clausesOfListsNonEmptyClauses()
    {
        const auto p = ctf();
        const auto e = parseExplanation("F(psi_ba_rf) & G((psi_ba_ra|psi_ba_bt) & !psi_ra_bf)", p);
        const auto g = clausesOf(e, Part::G);
        QCOMPARE(g.size(), size_t(2));
        QCOMPARE(g[0], (std::vector<int>{0, 2}));
        QCOMPARE(g[1], (std::vector<int>{3}));
    }
};

QTEST_APPLESS_MAIN(TestPrinters)
#include "tst_printers.moc"
