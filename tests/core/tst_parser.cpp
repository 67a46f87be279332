#include "logic/parser.h"
#include "logic/printers.h"
#include "logic/space.h"

#include <QtTest>

using namespace ltlens::logic;

namespace {
const PredicateSet kCtf =
    PredicateSet::fromNames({"psi_ba_ra", "psi_ba_rf", "psi_ba_bt", "psi_ra_bf"});
const PredicateSet kCtf5 =
    PredicateSet::fromNames({"psi_ba_ra", "psi_ba_rf", "psi_ba_bt", "psi_ra_bf", "psi_ba_bf"});
const char* kTargetReference = "F((psi_ba_rf)&(!psi_ra_bf)) & G(!psi_ba_ra|psi_ba_bt)";
} // namespace

class TestParser : public QObject {
    Q_OBJECT
private slots:
    void equivalentSyntaxes_data()
    {
        QTest::addColumn<QString>("text");
        QTest::newRow("reference") << kTargetReference;
        QTest::newRow("spaced") << "F( psi_ba_rf & !psi_ra_bf ) & G( !psi_ba_ra | psi_ba_bt )";
        QTest::newRow("words")
            << "F(psi_ba_rf and not psi_ra_bf) and G(not psi_ba_ra or psi_ba_bt)";
        QTest::newRow("unicode") << QString::fromUtf8(
            "◇(ψ_ba_rf ∧ ¬ψ_ra_bf) ∧ □(¬ψ_ba_ra ∨ ψ_ba_bt)");
        QTest::newRow("G first") << "G(psi_ba_bt | !psi_ba_ra) & F(!psi_ra_bf & psi_ba_rf)";
        QTest::newRow("doubled ops") << "F(psi_ba_rf && ~psi_ra_bf) && G(!psi_ba_ra || psi_ba_bt)";
        QTest::newRow("de morgan") << "F(!(!psi_ba_rf | psi_ra_bf)) & G(!(psi_ba_ra & !psi_ba_bt))";
        QTest::newRow("parenthesised parts")
            << "(F(psi_ba_rf&!psi_ra_bf)) & (G((!psi_ba_ra)|(psi_ba_bt)))";
    }

    void equivalentSyntaxes()
    {
        QFETCH(QString, text);
        const Explanation reference = parseExplanation(kTargetReference, kCtf);
        const Explanation e = parseExplanation(text.toStdString(), kCtf);
        QCOMPARE(canonicalKey(e), canonicalKey(reference));
        QCOMPARE(canonicalString(e, kCtf.names()), canonicalString(reference, kCtf.names()));
    }

    void referenceStructureIsKept()
    {
        const Explanation e = parseExplanation(kTargetReference, kCtf);
        QCOMPARE(QString::fromStdString(toReference(e, kCtf.names())), QString(kTargetReference));
        QVERIFY(e.form(Part::F) == NormalForm::Cnf);
        QCOMPARE(e.clause(1), 0);
        QCOMPARE(e.clause(3), 1);
    }

    void twoClauseForms()
    {
        const auto cnf =
            parseExplanation("F(psi_ba_rf) & G((psi_ba_ra|psi_ba_bt) & !psi_ra_bf)", kCtf);
        QVERIFY(cnf.form(Part::G) == NormalForm::Cnf);
        QCOMPARE(cnf.clause(0), 0);
        QCOMPARE(cnf.clause(3), 1);
        const auto dnf =
            parseExplanation("F(psi_ba_rf) & G((psi_ba_ra&psi_ba_bt) | !psi_ra_bf)", kCtf);
        QVERIFY(dnf.form(Part::G) == NormalForm::Dnf);
    }

    void unmentionedPredicatesAreUnused()
    {
        const auto e = parseExplanation("F(psi_ba_rf) & G(!psi_ba_ra)", kCtf);
        QVERIFY(e.part(2) == Part::Unused);
        QVERIFY(e.part(3) == Part::Unused);
        QVERIFY(!isInSpace(e, {4, true, false}));
        QVERIFY(isInSpace(e, {4, true, true}));
    }

    void errorsNameTheColumn_data()
    {
        QTest::addColumn<QString>("text");
        QTest::addColumn<int>("column");
        QTest::addColumn<QString>("fragment");
        QTest::newRow("missing paren") << "F(psi_ba_rf & G(psi_ba_ra)" << 15 << "temporal";
        QTest::newRow("unknown predicate")
            << "F(psi_x) & G(psi_ba_ra)" << 3 << "unknown predicate 'psi_x'";
        QTest::newRow("twice") << "F(psi_ba_rf) & G(psi_ba_rf)" << 18 << "occurs twice";
        QTest::newRow("bad char") << "F(psi_ba_rf) & G(psi_ba_ra $)" << 28
                                  << "unexpected character";
        QTest::newRow("no G") << "F(psi_ba_rf)" << 13 << "expected '&'";
        QTest::newRow("two F") << "F(psi_ba_rf) & F(psi_ba_ra)" << 16 << "F appears twice";
        QTest::newRow("three clauses")
            << "F(psi_ba_rf) & G(psi_ba_ra & psi_ba_bt & (psi_ra_bf | psi_ba_bf))" << 16
            << "3 clauses";
        QTest::newRow("nested")
            << "F(psi_ba_rf) & G(psi_ba_ra | (psi_ba_bt & (psi_ra_bf | !psi_ba_bf)))" << 16
            << "nested";
        QTest::newRow("trailing") << "F(psi_ba_rf) & G(psi_ba_ra) x" << 29 << "after the formula";
        QTest::newRow("empty part") << "F() & G(psi_ba_ra)" << 3 << "expected a predicate";
        QTest::newRow("not temporal")
            << "psi_ba_rf & G(psi_ba_ra)" << 1 << "expected F(...) or G(...)";
    }

    void errorsNameTheColumn()
    {
        QFETCH(QString, text);
        QFETCH(int, column);
        QFETCH(QString, fragment);
        try {
            parseExplanation(text.toStdString(), kCtf5);
            QFAIL("no error");
        } catch (const ParseError& e) {
            QCOMPARE(e.column(), column);
            QVERIFY2(QString::fromStdString(e.what()).contains(fragment), e.what());
        }
    }

    void unicodeColumnsCountCharacters()
    {
        try {
            parseExplanation("◇(ψ_ba_rf ∧ $) ∧ □(ψ_ba_ra)", kCtf);
            QFAIL("no error");
        } catch (const ParseError& e) {
            QCOMPARE(e.column(), 13);
        }
    }

    // parse(print(x)) has the key of x for every member of the N=4 clause space.
    void roundTripOverTheWholeSpace()
    {
        const SpaceOptions o{4, true, false};
        const ExplanationSpace space(o, kCtf.names());
        int checked = 0;
        for (std::uint64_t i = 0; i < space.vectorSpace(); ++i) {
            const Explanation e = space.vectorAt(i);
            if (!isInSpace(e, o))
                continue;
            const CanonicalKey key = canonicalKey(e);
            QCOMPARE(canonicalKey(parseExplanation(toReference(e, kCtf.names()), kCtf)), key);
            QCOMPARE(canonicalKey(parseExplanation(toUnicode(e, kCtf.names()), kCtf)), key);
            QCOMPARE(canonicalKey(parseExplanation(canonicalString(e, kCtf.names()), kCtf)), key);
            ++checked;
        }
        QCOMPARE(checked, 14336);
    }

    // Nesting is bounded: deep input is a ParseError with its column, never a stack overflow.
    void deepNestingIsRefused_data()
    {
        QTest::addColumn<QString>("text");
        QTest::addColumn<QString>("fragment");
        const auto nested = [](int depth) {
            return "F(" + QString(depth, '(') + "psi_ba_rf" + QString(depth, ')') +
                   ") & G(psi_ba_ra)";
        };
        QTest::newRow("257 parentheses") << nested(257) << "nests deeper than 256 levels";
        QTest::newRow("8,000 parentheses") << nested(8000) << "nests deeper than 256 levels";
        QString negated;
        for (int k = 0; k < 300; ++k)
            negated += "!(";
        QTest::newRow("negated parentheses")
            << "F(psi_ba_rf) & G(" + negated + "psi_ba_ra" + QString(300, ')') + ")"
            << "nests deeper than 256 levels";
        QTest::newRow("10^6 parentheses")
            << nested(1000000) << "bytes long; the limit is 16384";
        QTest::newRow("100,000 negations")
            << "F(" + QString(100000, '!') + "psi_ba_rf) & G(psi_ba_ra)"
            << "bytes long; the limit is 16384";
    }

    void deepNestingIsRefused()
    {
        QFETCH(QString, text);
        QFETCH(QString, fragment);
        try {
            parseExplanation(text.toStdString(), kCtf);
            QFAIL("no error");
        } catch (const ParseError& e) {
            QVERIFY2(QString::fromStdString(e.what()).contains(fragment), e.what());
        }
    }

    void nestingUpToTheLimitParses()
    {
        const QString text =
            "F(" + QString(255, '(') + "psi_ba_rf" + QString(255, ')') + ") & G(psi_ba_ra)";
        QCOMPARE(canonicalKey(parseExplanation(text.toStdString(), kCtf)),
                 canonicalKey(parseExplanation("F(psi_ba_rf) & G(psi_ba_ra)", kCtf)));
    }

    // A run of negations is read in one pass and means what its parity says; the clause shape of
    // what it negates is kept ('!!(a)' is not the unit clause '(a)').
    void negationRunsKeepTheirMeaning()
    {
        const auto key = [](const std::string& text) {
            return canonicalKey(parseExplanation(text, kCtf));
        };
        const std::string many(16001, '!'); // odd
        QCOMPARE(key("F(" + many + "psi_ba_rf) & G(psi_ba_ra)"),
                 key("F(!psi_ba_rf) & G(psi_ba_ra)"));
        QCOMPARE(key("F(" + many + "!psi_ba_rf) & G(psi_ba_ra)"),
                 key("F(psi_ba_rf) & G(psi_ba_ra)"));
        QCOMPARE(key("F(!!(psi_ba_rf) & (psi_ra_bf)) & G(psi_ba_ra)"),
                 key("F(!(!(psi_ba_rf)) & (psi_ra_bf)) & G(psi_ba_ra)"));
        QCOMPARE(key("F(!!!(psi_ba_rf | psi_ra_bf)) & G(psi_ba_ra)"),
                 key("F(!(psi_ba_rf | psi_ra_bf)) & G(psi_ba_ra)"));
    }

    void namesInSpecAreSorted()
    {
        const auto names = predicateNamesIn("F(b & !a) & G(c)");
        QCOMPARE(names, (std::vector<std::string>{"a", "b", "c"}));
    }
};

QTEST_APPLESS_MAIN(TestParser)
#include "tst_parser.moc"
