#pragma once

#include "explanation.h"
#include "predicate.h"

#include <string>
#include <vector>

namespace ltlens::logic {

// The reference format of the paper's code, e.g. F((psi_a)&(!psi_b)) & G(!psi_c|psi_d):
// literals `name`/`!name`; a two-clause part is `(A)op(B)`; a one-clause part is bare.
std::string toReference(const Explanation& e, const std::vector<std::string>& names);
// ◇(ψ_a ∧ ¬ψ_b) ∧ □(¬ψ_c ∨ ψ_d); a leading "psi" of a name becomes ψ.
std::string toUnicode(const Explanation& e, const std::vector<std::string>& names);
// \mathcal{F}(\psi_{\mathrm{a}} \wedge \neg\psi_{\mathrm{b}}) \wedge \mathcal{G}(...)
std::string toLatex(const Explanation& e, const std::vector<std::string>& names);
// "Eventually, psi_a holds and psi_b does not hold. Globally, ..." using predicate descriptions
// where the set has them.
std::string toEnglish(const Explanation& e, const PredicateSet& predicates);

// The canonical form of e in the reference format: the form `ltlens-cli canon` prints.
inline std::string canonicalString(const Explanation& e, const std::vector<std::string>& names)
{
    return toReference(canonicalize(e), names);
}

// Non-empty clauses of a part in clause order, each listing predicate indices in order.
std::vector<std::vector<int>> clausesOf(const Explanation& e, Part p);

} // namespace ltlens::logic
