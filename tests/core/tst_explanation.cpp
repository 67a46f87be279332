#include "logic/explanation.h"
#include "util/errors.h"

#include <QtTest>

using namespace ltlens::logic;

class TestExplanation : public QObject {
    Q_OBJECT
private slots:
    void encodeDecodeRoundTripsEveryVector()
    {
        for (bool unused : {false, true}) {
            const SpaceOptions o{3, true, unused};
            for (std::uint64_t index = 0; index < (1ULL << o.bitCount()); ++index) {
                BitVector bits(static_cast<size_t>(o.bitCount()));
                for (int k = 0; k < o.bitCount(); ++k)
                    bits[static_cast<size_t>(k)] = (index >> k) & 1U;
                QCOMPARE(encode(decode(bits, o), o), bits);
            }
        }
    }

    void bitLayoutFollowsThePaper()
    {
        // F(a & !b) & G(c): neg = 010, part = 001, clause = 000, forms: F DNF, G CNF.
        Explanation e(3);
        e.setNegated(1, true);
        e.setPart(2, Part::G);
        e.setForm(Part::F, NormalForm::Dnf);
        QCOMPARE(QString::fromStdString(toBitString(encode(e, {3, true, false}))), QString("01000100010"));
        // With unused predicates the used bits sit between the clause bits and the forms.
        QCOMPARE(QString::fromStdString(toBitString(encode(e, {3, true, true}))), QString("01000100011110"));
    }

    void validityNeedsBothParts()
    {
        Explanation e(3);
        QVERIFY(!e.isValid()); // everything in phi_F
        e.setPart(0, Part::G);
        QVERIFY(e.isValid());
        e.setPart(1, Part::Unused);
        e.setPart(2, Part::Unused);
        QVERIFY(!e.isValid()); // phi_F empty
    }

    void spaceMembership()
    {
        Explanation e(3);
        e.setPart(0, Part::G);
        e.setClause(1, 1);
        QVERIFY(isInSpace(e, {3, true, false}));
        QVERIFY(!isInSpace(e, {3, false, false})); // clause bits are fixed to 0 without clauses
        e.setClause(1, 0);
        e.setPart(2, Part::Unused);
        QVERIFY(!isInSpace(e, {3, true, false}));
        QVERIFY(isInSpace(e, {3, true, true}));
    }

    void decodeRejectsBadInput()
    {
        QVERIFY_THROWS_EXCEPTION(ltlens::InputError, decode(BitVector(5, 0), {3, true, false}));
        QVERIFY_THROWS_EXCEPTION(ltlens::InputError, fromBitString("0102"));
        BitVector bad(11, 0);
        bad[3] = 2;
        QVERIFY_THROWS_EXCEPTION(ltlens::InputError, decode(bad, {3, true, false}));
    }

    void truthTableOfKnownParts()
    {
        // phi_F = a | b (CNF, one clause), phi_G = !c
        Explanation e(3);
        e.setPart(2, Part::G);
        e.setNegated(2, true);
        QCOMPARE(truthTable(e, Part::F), std::uint64_t(0b11101110));
        QCOMPARE(truthTable(e, Part::G), std::uint64_t(0b00001111));
        e.setForm(Part::F, NormalForm::Dnf); // a & b
        QCOMPARE(truthTable(e, Part::F), std::uint64_t(0b10001000));
        e.setClause(1, 1); // DNF two unit clauses (a)|(b) = a | b
        QCOMPARE(truthTable(e, Part::F), std::uint64_t(0b11101110));
    }

    void canonicalFormMergesUnitClauses()
    {
        Explanation a(3); // F((a)&(b)) & G(c) as CNF with two unit clauses
        a.setPart(2, Part::G);
        a.setClause(1, 1);
        Explanation b(3); // F(a&b) & G(c) as a one-clause DNF
        b.setPart(2, Part::G);
        b.setForm(Part::F, NormalForm::Dnf);
        QCOMPARE(canonicalKey(a), canonicalKey(b));
        QVERIFY(canonicalize(a) == canonicalize(b));
    }
};

QTEST_APPLESS_MAIN(TestExplanation)
#include "tst_explanation.moc"
