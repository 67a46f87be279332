#include "logic/printers.h"
#include "logic/space.h"

#include <QtTest>

#include <map>
#include <set>

using namespace ltlens::logic;

namespace {
std::vector<std::string> names(int n)
{
    std::vector<std::string> out;
    for (int i = 0; i < n; ++i)
        out.push_back("p" + std::to_string(i));
    return out;
}
} // namespace

class TestSpace : public QObject {
    Q_OBJECT
private slots:
    void counts_data()
    {
        QTest::addColumn<int>("n");
        QTest::addColumn<bool>("clauses");
        QTest::addColumn<bool>("unused");
        QTest::addColumn<qint64>("strings");
        QTest::addColumn<int>("classes");
        QTest::newRow("N=3") << 3 << false << false << qint64(96) << 96;
        QTest::newRow("N=3 clauses") << 3 << true << false << qint64(288) << 96;
        QTest::newRow("N=4") << 4 << false << false << qint64(640) << 640;
        QTest::newRow("N=4 clauses") << 4 << true << false << qint64(5248) << 1408;
        QTest::newRow("N=5") << 5 << false << false << qint64(3200) << 3200;
        QTest::newRow("N=5 clauses") << 5 << true << false << qint64(63360) << 15360;
        QTest::newRow("N=3 unused") << 3 << false << true << qint64(120) << 120;
        QTest::newRow("N=3 clauses unused") << 3 << true << true << qint64(312) << 120;
        QTest::newRow("N=4 unused") << 4 << false << true << qint64(1072) << 1072;
        QTest::newRow("N=4 clauses unused") << 4 << true << true << qint64(6448) << 1840;
    }

    void counts()
    {
        QFETCH(int, n);
        QFETCH(bool, clauses);
        QFETCH(bool, unused);
        QFETCH(qint64, strings);
        QFETCH(int, classes);
        const ExplanationSpace space({n, clauses, unused}, names(n));
        QCOMPARE(space.stringCount(), strings);
        QCOMPARE(space.classCount(), classes);
    }

    void paperVectorCount()
    {
        // 14,336 valid 3N+2 bit vectors for the paper's four predicates.
        const ExplanationSpace space({4, true, false}, names(4));
        QCOMPARE(space.bitVectorCount(), qint64(14336));
    }

    void canonicalFormAgreesWithKeys_data()
    {
        QTest::addColumn<bool>("unused");
        QTest::newRow("N=4 clauses") << false;
        QTest::newRow("N=4 clauses unused") << true;
    }

    // canonicalize(x) == canonicalize(y) iff key(x) == key(y), over every member of the space.
    void canonicalFormAgreesWithKeys()
    {
        QFETCH(bool, unused);
        const SpaceOptions o{4, true, unused};
        const ExplanationSpace space(o, names(4));
        std::map<std::string, CanonicalKey> keyOfForm;
        std::map<CanonicalKey, std::string> formOfKey;
        for (std::uint64_t i = 0; i < space.vectorSpace(); ++i) {
            const Explanation e = space.vectorAt(i);
            if (!isInSpace(e, o))
                continue;
            const std::string form = toBitString(encode(canonicalize(e), o));
            const CanonicalKey key = canonicalKey(e);
            QCOMPARE(canonicalKey(canonicalize(e)), key);
            auto [a, newForm] = keyOfForm.emplace(form, key);
            QVERIFY(a->second == key);
            auto [b, newKey] = formOfKey.emplace(key, form);
            QCOMPARE(b->second, form);
        }
        QCOMPARE(static_cast<int>(formOfKey.size()), space.classCount());
    }

    void classesAreSortedAndIndexed()
    {
        const ExplanationSpace space({3, true, false}, names(3));
        for (int k = 0; k < space.classCount(); ++k) {
            const auto& c = space.classes()[static_cast<size_t>(k)];
            QCOMPARE(space.classIndex(c.key).value_or(-1), k);
            if (k > 0)
                QVERIFY(toReference(space.classes()[static_cast<size_t>(k - 1)].canonical, space.names()) <
                        toReference(c.canonical, space.names()));
        }
    }

    void neighbourhoodIsSingleFlipsDeduplicated()
    {
        const SpaceOptions o{4, true, false};
        const ExplanationSpace space(o, names(4));
        for (std::uint64_t i = 0; i < space.vectorSpace(); i += 7) {
            const Explanation phi = space.vectorAt(i);
            if (!isInSpace(phi, o))
                continue;
            const auto nb = neighbourhood(phi, o);
            std::set<CanonicalKey> keys;
            const BitVector bits = encode(phi, o);
            for (const auto& e : nb) {
                QVERIFY(isInSpace(e, o));
                QVERIFY(canonicalKey(e) != canonicalKey(phi));
                QVERIFY(keys.insert(canonicalKey(e)).second);
                const BitVector other = encode(e, o);
                int differing = 0;
                for (size_t k = 0; k < bits.size(); ++k)
                    differing += bits[k] != other[k];
                QCOMPARE(differing, 1);
            }
            // Every valid flip's class is represented.
            for (size_t k = 0; k < bits.size(); ++k) {
                BitVector f = bits;
                f[k] ^= 1U;
                const Explanation e = decode(f, o);
                if (isInSpace(e, o) && canonicalKey(e) != canonicalKey(phi))
                    QVERIFY(keys.count(canonicalKey(e)));
            }
        }
    }

    void neighbourhoodOfThePaperTarget()
    {
        // F(b & !d) & G(!a | c) over (a, b, c, d) written as in the reference: F((b)&(!d)).
        Explanation phi(4);
        phi.setNegated(0, true);
        phi.setNegated(3, true);
        phi.setPart(0, Part::G);
        phi.setPart(2, Part::G);
        phi.setClause(3, 1); // F: (b)&(!d) -> two CNF unit clauses
        const SpaceOptions o{4, true, false};
        const auto nb = neighbourhood(phi, o);
        // 14 bits: 4 negations + 4 part flips (one leaves F empty? no: F has 2, G has 2) +
        // 4 clause flips + 2 forms, minus flips that keep the class.
        QVERIFY(nb.size() >= 9 && nb.size() <= 14);
        for (const auto& e : nb)
            QVERIFY(canonicalKey(e) != canonicalKey(phi));
    }

    void noClauseSpaceNeverFlipsClauseBits()
    {
        const SpaceOptions o{4, false, false};
        Explanation phi(4);
        phi.setPart(3, Part::G);
        for (const auto& e : neighbourhood(phi, o))
            for (int i = 0; i < 4; ++i)
                QCOMPARE(e.clause(i), 0);
    }

    void expansionSetFlipsFormsOfNeighbours()
    {
        const SpaceOptions o{4, true, false};
        Explanation phi(4);
        phi.setPart(2, Part::G);
        phi.setPart(3, Part::G);
        const auto nb = neighbourhood(phi, o);
        const auto ex = expansionSet(phi, o);
        std::set<CanonicalKey> nbKeys;
        for (const auto& e : nb)
            nbKeys.insert(canonicalKey(e));
        std::set<CanonicalKey> exKeys;
        for (const auto& e : ex) {
            QVERIFY(isInSpace(e, o));
            QVERIFY(!nbKeys.count(canonicalKey(e)));
            QVERIFY(canonicalKey(e) != canonicalKey(phi));
            QVERIFY(exKeys.insert(canonicalKey(e)).second);
            // It differs from some neighbour in the form bits only.
            bool fromNeighbour = false;
            for (const auto& n : nb) {
                Explanation m = n;
                m.setForm(Part::F, e.form(Part::F));
                m.setForm(Part::G, e.form(Part::G));
                fromNeighbour = fromNeighbour || m == e;
            }
            QVERIFY(fromNeighbour);
        }
        QVERIFY(!ex.empty());
    }
};

QTEST_APPLESS_MAIN(TestSpace)
#include "tst_space.moc"
