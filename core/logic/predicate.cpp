#include "predicate.h"

#include "util/errors.h"

#include <algorithm>
#include <array>
#include <cctype>

namespace ltlens::logic {

namespace {
constexpr std::array<std::string_view, 5> kReserved = {"F", "G", "and", "or", "not"};
}

const char* toString(Comparison comparison)
{
    return comparison == Comparison::Greater ? ">" : "<";
}

std::optional<Comparison> comparisonFromString(std::string_view text)
{
    if (text == "<")
        return Comparison::Less;
    if (text == ">")
        return Comparison::Greater;
    return std::nullopt;
}

double Predicate::robustness(double featureValue) const
{
    return comparison == Comparison::Less ? threshold - featureValue : featureValue - threshold;
}

bool isValidPredicateName(std::string_view name)
{
    if (name.empty())
        return false;
    if (std::find(kReserved.begin(), kReserved.end(), name) != kReserved.end())
        return false;
    const auto first = static_cast<unsigned char>(name.front());
    if (!std::isalpha(first) && first != '_')
        return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
        const auto u = static_cast<unsigned char>(c);
        return std::isalnum(u) || u == '_';
    });
}

PredicateSet::PredicateSet(std::vector<Predicate> predicates)
    : m_predicates(std::move(predicates))
{
    for (size_t i = 0; i < m_predicates.size(); ++i) {
        const auto& name = m_predicates[i].name;
        if (!isValidPredicateName(name))
            throw InputError("predicate name '" + name +
                             "' is not an identifier (letters, digits, '_'; not F, G, and, or, not)");
        for (size_t j = 0; j < i; ++j)
            if (m_predicates[j].name == name)
                throw InputError("predicate '" + name + "' is defined twice");
    }
}

PredicateSet PredicateSet::fromNames(const std::vector<std::string>& names)
{
    std::vector<Predicate> predicates;
    predicates.reserve(names.size());
    for (const auto& n : names)
        predicates.push_back(Predicate{n, {}, 0.0, {}});
    return PredicateSet(std::move(predicates));
}

std::vector<std::string> PredicateSet::names() const
{
    std::vector<std::string> out;
    out.reserve(m_predicates.size());
    for (const auto& p : m_predicates)
        out.push_back(p.name);
    return out;
}

std::optional<int> PredicateSet::indexOf(std::string_view name) const
{
    for (size_t i = 0; i < m_predicates.size(); ++i)
        if (m_predicates[i].name == name)
            return static_cast<int>(i);
    return std::nullopt;
}

} // namespace ltlens::logic
