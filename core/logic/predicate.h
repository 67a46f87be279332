#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ltlens::logic {

// The direction of a predicate's comparison. Less is the paper's only form and the default.
enum class Comparison { Less, Greater };

// "<" or ">", as written in experiment files and captions.
const char* toString(Comparison comparison);
// Nullopt for anything but "<" and ">".
std::optional<Comparison> comparisonFromString(std::string_view text);

// An atomic predicate psi = f(s) < c (or f(s) > c) over a named environment feature f.
// Robustness is c - f(s) (or f(s) - c); the predicate holds iff the robustness is > 0.
struct Predicate {
    std::string name;
    std::string feature;
    double threshold = 0.0;
    std::string description; // optional English phrase, e.g. "the blue agent is at the red flag"
    // Last, so that the brace initialisers written before it existed keep their meaning.
    Comparison comparison = Comparison::Less;

    double robustness(double featureValue) const;
};

// The ordered predicates of an experiment. The order fixes the bit positions of the encoding.
class PredicateSet {
public:
    PredicateSet() = default;
    // Throws InputError on an invalid or repeated name.
    explicit PredicateSet(std::vector<Predicate> predicates);
    // Predicates with names only (feature and threshold unknown), e.g. for `ltlens-cli space`.
    static PredicateSet fromNames(const std::vector<std::string>& names);

    int size() const { return static_cast<int>(m_predicates.size()); }
    bool empty() const { return m_predicates.empty(); }
    const Predicate& operator[](int i) const { return m_predicates[static_cast<size_t>(i)]; }
    const std::vector<Predicate>& all() const { return m_predicates; }
    std::vector<std::string> names() const;
    std::optional<int> indexOf(std::string_view name) const;

private:
    std::vector<Predicate> m_predicates;
};

// Names are identifiers: a letter or '_' first, then letters, digits or '_'. "F" and "G" and the
// word operators are reserved.
bool isValidPredicateName(std::string_view name);

} // namespace ltlens::logic
