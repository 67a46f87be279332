#pragma once

#include "explanation.h"
#include "formula.h"
#include "predicate.h"

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ltlens::logic {

// A formula that does not parse or is not in the explanation class. column() is 1-based and
// counts characters (not bytes); 0 when the problem is not tied to one place.
class ParseError : public std::runtime_error {
public:
    ParseError(const std::string& message, int column);
    int column() const { return m_column; }
    const std::string& detail() const { return m_detail; }

private:
    int m_column;
    std::string m_detail;
};

// The syntax tree of `F(...) & G(...)` before it is mapped onto predicates.
struct ParsedSpec {
    Formula f; // atoms index into `names`
    Formula g;
    std::vector<std::string> names; // in order of first appearance
    struct Occurrence {
        int name;
        int column;
    };
    std::vector<Occurrence> occurrences; // every atom as written
    int fColumn = 0;
    int gColumn = 0;
};

// Longer formulas are refused before they are read.
inline constexpr size_t kMaxFormulaBytes = 16384;

// Accepts the reference format and these spellings, with any spacing:
//   not: ! not ¬ ~    and: & && and ∧    or: | || or ∨    F: F ◇    G: G □
// The two temporal parts may come in either order. A leading ψ in a name reads as "psi".
ParsedSpec parseSpec(std::string_view text);

// Parses `text` and maps it onto `predicates`: each part must be a CNF or DNF with at most two
// clauses, each predicate may occur once. Predicates that do not occur are unused.
// Throws ParseError (syntax, unknown predicate, outside the class).
Explanation parseExplanation(std::string_view text, const PredicateSet& predicates);

// The predicate names a spec mentions, sorted: the default predicate order of `canon`.
std::vector<std::string> predicateNamesIn(std::string_view text);

} // namespace ltlens::logic
