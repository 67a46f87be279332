#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ltlens::logic {

enum class Part : std::uint8_t { F = 0, G = 1, Unused = 2 };
enum class NormalForm : std::uint8_t { Cnf = 0, Dnf = 1 };

// Which explanations make up a search space.
struct SpaceOptions {
    int predicateCount = 0;
    bool clauses = true;           // false: every clause bit is fixed to 0 (the paper's 640/96 spaces)
    bool unusedPredicates = false; // a predicate may be in neither part (4N+2 bits)

    int bitCount() const { return (unusedPredicates ? 4 : 3) * predicateCount + 2; }
};

inline constexpr int kMaxPredicates = 6; // truth tables are 64-bit masks

// One candidate F(phi_F) & G(phi_G) in the paper's bit-vector terms. phi_F and phi_G are CNF or
// DNF formulas with up to two clauses; every used predicate sits in exactly one part and clause.
// In CNF a clause is a disjunction and the clauses are conjoined; in DNF the reverse.
class Explanation {
public:
    Explanation() = default;
    explicit Explanation(int predicateCount);

    int predicateCount() const { return m_n; }

    bool negated(int i) const { return bit(m_negated, i); }
    Part part(int i) const;
    int clause(int i) const { return bit(m_clause, i) ? 1 : 0; }
    NormalForm form(Part p) const { return p == Part::G ? m_formG : m_formF; }
    bool used(int i) const { return !bit(m_unused, i); }
    // The raw part bit, kept for unused predicates too so that decode(encode(x)) == x.
    bool partBit(int i) const { return bit(m_inG, i); }

    void setNegated(int i, bool v) { setBit(m_negated, i, v); }
    void setPart(int i, Part p);
    void setClause(int i, int c) { setBit(m_clause, i, c != 0); }
    void setForm(Part p, NormalForm f) { (p == Part::G ? m_formG : m_formF) = f; }
    void setPartBit(int i, bool inG) { setBit(m_inG, i, inG); }
    void setUsed(int i, bool v) { setBit(m_unused, i, !v); }

    // Each of phi_F and phi_G has at least one predicate.
    bool isValid() const;
    int countIn(Part p) const;

    friend bool operator==(const Explanation&, const Explanation&) = default;

private:
    static bool bit(std::uint32_t mask, int i) { return (mask >> i) & 1U; }
    static void setBit(std::uint32_t& mask, int i, bool v)
    {
        mask = v ? (mask | (1U << i)) : (mask & ~(1U << i));
    }

    int m_n = 0;
    std::uint32_t m_negated = 0;
    std::uint32_t m_inG = 0;
    std::uint32_t m_clause = 0;
    std::uint32_t m_unused = 0;
    NormalForm m_formF = NormalForm::Cnf;
    NormalForm m_formG = NormalForm::Cnf;
};

// The paper's bit vector: negation[N] | part[N] (0 = phi_F, 1 = phi_G) | clause[N] |
// (used[N], only with unused predicates) | form of phi_F | form of phi_G (0 = CNF, 1 = DNF).
using BitVector = std::vector<std::uint8_t>;
BitVector encode(const Explanation& e, const SpaceOptions& options);
// Throws InputError when the length does not match the options or a value is not 0/1.
Explanation decode(const BitVector& bits, const SpaceOptions& options);
std::string toBitString(const BitVector& bits);
BitVector fromBitString(const std::string& text); // throws InputError on characters other than 0/1

// Whether e is a member of the space: valid, right size, clause bits 0 in "no clauses" mode,
// every predicate used unless unused predicates are allowed.
bool isInSpace(const Explanation& e, const SpaceOptions& options);

// Semantics: the truth table of each part over all 2^N assignments (bit r of the mask is the
// value under the assignment whose bit i is predicate i).
std::uint64_t truthTable(const Explanation& e, Part p);

// Two explanations are the same candidate iff their keys are equal.
struct CanonicalKey {
    std::uint64_t f = 0;
    std::uint64_t g = 0;
    friend bool operator==(const CanonicalKey&, const CanonicalKey&) = default;
    friend auto operator<=>(const CanonicalKey&, const CanonicalKey&) = default;
    std::string toHex() const;
};
struct CanonicalKeyHash {
    size_t operator()(const CanonicalKey& k) const noexcept
    {
        return static_cast<size_t>(k.f * 0x9E3779B97F4A7C15ULL ^ (k.g + 0x632BE59BD9B4E019ULL));
    }
};
CanonicalKey canonicalKey(const Explanation& e);

// The class representative: single clauses where the formula has one, clauses ordered by their
// lowest predicate, unused predicates zeroed. canonicalize(x) == canonicalize(y) iff their keys
// are equal.
Explanation canonicalize(const Explanation& e);

} // namespace ltlens::logic
