#include "explanation.h"

#include "util/errors.h"

#include <algorithm>
#include <array>
#include <cstdio>

namespace ltlens::logic {

Explanation::Explanation(int predicateCount)
    : m_n(predicateCount)
{
    if (predicateCount < 1 || predicateCount > 31)
        throw InputError("an explanation needs 1 to 31 predicates, not " +
                         std::to_string(predicateCount));
}

Part Explanation::part(int i) const
{
    if (bit(m_unused, i))
        return Part::Unused;
    return bit(m_inG, i) ? Part::G : Part::F;
}

void Explanation::setPart(int i, Part p)
{
    setBit(m_unused, i, p == Part::Unused);
    if (p != Part::Unused)
        setBit(m_inG, i, p == Part::G);
}

int Explanation::countIn(Part p) const
{
    int count = 0;
    for (int i = 0; i < m_n; ++i)
        count += part(i) == p ? 1 : 0;
    return count;
}

bool Explanation::isValid() const
{
    return m_n > 0 && countIn(Part::F) > 0 && countIn(Part::G) > 0;
}

BitVector encode(const Explanation& e, const SpaceOptions& options)
{
    const int n = options.predicateCount;
    BitVector bits(static_cast<size_t>(options.bitCount()), 0);
    for (int i = 0; i < n; ++i) {
        bits[static_cast<size_t>(i)] = e.negated(i);
        bits[static_cast<size_t>(n + i)] = e.partBit(i);
        bits[static_cast<size_t>(2 * n + i)] = static_cast<std::uint8_t>(e.clause(i));
        if (options.unusedPredicates)
            bits[static_cast<size_t>(3 * n + i)] = e.used(i);
    }
    bits[bits.size() - 2] = static_cast<std::uint8_t>(e.form(Part::F));
    bits[bits.size() - 1] = static_cast<std::uint8_t>(e.form(Part::G));
    return bits;
}

Explanation decode(const BitVector& bits, const SpaceOptions& options)
{
    if (static_cast<int>(bits.size()) != options.bitCount())
        throw InputError("a bit vector for " + std::to_string(options.predicateCount) +
                         " predicates" + (options.unusedPredicates ? " with unused predicates" : "") +
                         " has " + std::to_string(options.bitCount()) + " bits, not " +
                         std::to_string(bits.size()));
    for (size_t k = 0; k < bits.size(); ++k)
        if (bits[k] > 1)
            throw InputError("bit " + std::to_string(k) + " is neither 0 nor 1");
    const int n = options.predicateCount;
    Explanation e(n);
    for (int i = 0; i < n; ++i) {
        e.setNegated(i, bits[static_cast<size_t>(i)] != 0);
        e.setPartBit(i, bits[static_cast<size_t>(n + i)] != 0);
        e.setClause(i, bits[static_cast<size_t>(2 * n + i)]);
        if (options.unusedPredicates)
            e.setUsed(i, bits[static_cast<size_t>(3 * n + i)] != 0);
    }
    e.setForm(Part::F, static_cast<NormalForm>(bits[bits.size() - 2]));
    e.setForm(Part::G, static_cast<NormalForm>(bits[bits.size() - 1]));
    return e;
}

std::string toBitString(const BitVector& bits)
{
    std::string s;
    s.reserve(bits.size());
    for (auto b : bits)
        s.push_back(b ? '1' : '0');
    return s;
}

BitVector fromBitString(const std::string& text)
{
    BitVector bits;
    bits.reserve(text.size());
    for (size_t k = 0; k < text.size(); ++k) {
        if (text[k] != '0' && text[k] != '1')
            throw InputError("bit vector: column " + std::to_string(k + 1) + ": expected 0 or 1, found '" +
                             std::string(1, text[k]) + "'");
        bits.push_back(text[k] == '1' ? 1 : 0);
    }
    return bits;
}

bool isInSpace(const Explanation& e, const SpaceOptions& options)
{
    if (e.predicateCount() != options.predicateCount || !e.isValid())
        return false;
    for (int i = 0; i < e.predicateCount(); ++i) {
        if (!options.clauses && e.clause(i) != 0)
            return false;
        if (!options.unusedPredicates && !e.used(i))
            return false;
    }
    return true;
}

namespace {

// Value of one part under assignment `row` (bit i = predicate i holds).
bool evaluatePart(const Explanation& e, Part p, std::uint32_t row)
{
    const bool cnf = e.form(p) == NormalForm::Cnf;
    // Inner connector: CNF clauses are disjunctions, DNF clauses conjunctions.
    std::array<int, 2> size{0, 0};
    std::array<bool, 2> value{!cnf, !cnf};
    for (int i = 0; i < e.predicateCount(); ++i) {
        if (e.part(i) != p)
            continue;
        const bool lit = (((row >> i) & 1U) != 0) != e.negated(i);
        const int c = e.clause(i);
        ++size[static_cast<size_t>(c)];
        value[static_cast<size_t>(c)] = cnf ? (value[static_cast<size_t>(c)] || lit)
                                            : (value[static_cast<size_t>(c)] && lit);
    }
    bool result = cnf; // outer connector: CNF conjoins clauses, DNF disjoins them
    for (size_t c = 0; c < 2; ++c) {
        if (size[c] == 0)
            continue;
        result = cnf ? (result && value[c]) : (result || value[c]);
    }
    return result;
}

} // namespace

std::uint64_t truthTable(const Explanation& e, Part p)
{
    if (e.predicateCount() > kMaxPredicates)
        throw InputError("canonical keys support at most " + std::to_string(kMaxPredicates) +
                         " predicates, not " + std::to_string(e.predicateCount()));
    const std::uint32_t rows = 1U << e.predicateCount();
    std::uint64_t table = 0;
    for (std::uint32_t r = 0; r < rows; ++r)
        if (evaluatePart(e, p, r))
            table |= (1ULL << r);
    return table;
}

CanonicalKey canonicalKey(const Explanation& e)
{
    return CanonicalKey{truthTable(e, Part::F), truthTable(e, Part::G)};
}

std::string CanonicalKey::toHex() const
{
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%016llx:%016llx", static_cast<unsigned long long>(f),
                  static_cast<unsigned long long>(g));
    return buffer;
}

Explanation canonicalize(const Explanation& e)
{
    Explanation out = e;
    const int n = e.predicateCount();
    for (int i = 0; i < n; ++i) {
        if (!e.used(i)) {
            out.setNegated(i, false);
            out.setPartBit(i, false);
            out.setClause(i, 0);
        }
    }
    for (Part p : {Part::F, Part::G}) {
        std::array<int, 2> size{0, 0};
        std::array<int, 2> lowest{n, n};
        for (int i = 0; i < n; ++i) {
            if (e.part(i) != p)
                continue;
            const auto c = static_cast<size_t>(e.clause(i));
            ++size[c];
            lowest[c] = std::min(lowest[c], i);
        }
        const int total = size[0] + size[1];
        const bool twoClauses = size[0] > 0 && size[1] > 0;
        if (twoClauses && size[0] == 1 && size[1] == 1) {
            // (a)&(b) is the single clause a&b: the outer connector becomes the inner one.
            out.setForm(p, e.form(p) == NormalForm::Cnf ? NormalForm::Dnf : NormalForm::Cnf);
            for (int i = 0; i < n; ++i)
                if (e.part(i) == p)
                    out.setClause(i, 0);
        } else if (twoClauses) {
            const bool swap = lowest[1] < lowest[0];
            for (int i = 0; i < n; ++i)
                if (e.part(i) == p)
                    out.setClause(i, swap ? 1 - e.clause(i) : e.clause(i));
        } else {
            for (int i = 0; i < n; ++i)
                if (e.part(i) == p)
                    out.setClause(i, 0);
            if (total == 1)
                out.setForm(p, NormalForm::Cnf);
        }
    }
    // A part without predicates (invalid explanation) has no meaningful form.
    for (Part p : {Part::F, Part::G})
        if (out.countIn(p) == 0)
            out.setForm(p, NormalForm::Cnf);
    return out;
}

} // namespace ltlens::logic
