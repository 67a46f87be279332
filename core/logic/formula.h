#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ltlens::logic {

class Explanation;
enum class Part : std::uint8_t;

// A propositional formula over predicate indices: automaton guards and parsed parts.
struct Formula {
    enum class Kind { True, False, Atom, Not, And, Or };
    Kind kind = Kind::True;
    int atom = -1;
    std::vector<Formula> children;

    static Formula truth() { return {Kind::True, -1, {}}; }
    static Formula falsity() { return {Kind::False, -1, {}}; }
    static Formula atomic(int index) { return {Kind::Atom, index, {}}; }
    static Formula negation(Formula f);
    static Formula conjunction(std::vector<Formula> fs);
    static Formula disjunction(std::vector<Formula> fs);

    friend bool operator==(const Formula&, const Formula&) = default;
};

// Robustness: atoms read rho[atom]; not = -x; and = min; or = max; true = +inf; false = -inf.
double robustness(const Formula& f, std::span<const double> rho);
// The tie rule: a formula holds iff its robustness is > 0. At rho = 0 both psi and !psi are false.
inline bool holds(const Formula& f, std::span<const double> rho) { return robustness(f, rho) > 0.0; }

// phi_F or phi_G of an explanation as a formula (CNF: and of ors; DNF: or of ands).
Formula partFormula(const Explanation& e, Part p);

// Robustness of one part straight from the explanation's structure (the hot path of the
// learners: no allocation).
double partRobustness(const Explanation& e, Part p, std::span<const double> rho);

// ASCII rendering with `!`, `&`, `|`, names from `names`.
std::string toAscii(const Formula& f, const std::vector<std::string>& names);

} // namespace ltlens::logic
