#include "space.h"

#include "printers.h"
#include "util/errors.h"

#include <algorithm>
#include <unordered_set>

namespace ltlens::logic {

namespace {

BitVector bitsOfIndex(std::uint64_t index, int bitCount)
{
    BitVector bits(static_cast<size_t>(bitCount));
    for (int k = 0; k < bitCount; ++k)
        bits[static_cast<size_t>(k)] = static_cast<std::uint8_t>((index >> k) & 1U);
    return bits;
}

} // namespace

ExplanationSpace::ExplanationSpace(SpaceOptions options, std::vector<std::string> names)
    : m_options(options)
    , m_names(std::move(names))
{
    const int n = m_options.predicateCount;
    if (n < 2)
        throw InputError("a space needs at least 2 predicates (one for each part), not " +
                         std::to_string(n));
    if (n > kMaxPredicates)
        throw InputError("a space supports at most " + std::to_string(kMaxPredicates) +
                         " predicates, not " + std::to_string(n));
    if (static_cast<int>(m_names.size()) != n)
        throw InputError("a space over " + std::to_string(n) + " predicates needs as many names");

    struct Acc {
        ExplanationClass cls;
        std::unordered_set<std::string> strings;
    };
    std::unordered_map<CanonicalKey, size_t, CanonicalKeyHash> where;
    std::vector<Acc> acc;
    std::unordered_set<std::string> allStrings;
    const std::uint64_t total = vectorSpace();
    for (std::uint64_t index = 0; index < total; ++index) {
        const Explanation e = vectorAt(index);
        if (!isInSpace(e, m_options))
            continue;
        ++m_bitVectors;
        const CanonicalKey key = canonicalKey(e);
        auto [it, inserted] = where.try_emplace(key, acc.size());
        if (inserted)
            acc.push_back(Acc{ExplanationClass{key, canonicalize(e), 0, 0}, {}});
        Acc& a = acc[it->second];
        ++a.cls.bitVectors;
        std::string s = toReference(e, m_names);
        a.strings.insert(s);
        allStrings.insert(std::move(s));
    }
    m_strings = static_cast<std::int64_t>(allStrings.size());

    std::vector<std::pair<std::string, size_t>> order;
    order.reserve(acc.size());
    for (size_t k = 0; k < acc.size(); ++k)
        order.emplace_back(toReference(acc[k].cls.canonical, m_names), k);
    std::sort(order.begin(), order.end());
    m_classes.reserve(acc.size());
    for (const auto& [text, k] : order) {
        acc[k].cls.referenceStrings = static_cast<int>(acc[k].strings.size());
        m_index.emplace(acc[k].cls.key, static_cast<int>(m_classes.size()));
        m_classes.push_back(acc[k].cls);
    }
}

std::optional<int> ExplanationSpace::classIndex(const CanonicalKey& key) const
{
    auto it = m_index.find(key);
    if (it == m_index.end())
        return std::nullopt;
    return it->second;
}

Explanation ExplanationSpace::vectorAt(std::uint64_t index) const
{
    return decode(bitsOfIndex(index, m_options.bitCount()), m_options);
}

std::uint64_t ExplanationSpace::indexOf(const Explanation& e) const
{
    const BitVector bits = encode(e, m_options);
    std::uint64_t index = 0;
    for (size_t k = 0; k < bits.size(); ++k)
        index |= static_cast<std::uint64_t>(bits[k]) << k;
    return index;
}

std::vector<Explanation> neighbourhood(const Explanation& phi, const SpaceOptions& options)
{
    const CanonicalKey self = canonicalKey(phi);
    std::unordered_set<CanonicalKey, CanonicalKeyHash> seen{self};
    std::vector<Explanation> out;
    const BitVector bits = encode(phi, options);
    for (size_t k = 0; k < bits.size(); ++k) {
        BitVector flipped = bits;
        flipped[k] ^= 1U;
        const Explanation e = decode(flipped, options);
        if (!isInSpace(e, options))
            continue;
        if (seen.insert(canonicalKey(e)).second)
            out.push_back(e);
    }
    return out;
}

std::vector<Explanation> expansionSet(const Explanation& phi, const SpaceOptions& options)
{
    const std::vector<Explanation> neighbours = neighbourhood(phi, options);
    std::unordered_set<CanonicalKey, CanonicalKeyHash> seen{canonicalKey(phi)};
    for (const auto& nb : neighbours)
        seen.insert(canonicalKey(nb));
    std::vector<Explanation> out;
    auto flip = [](NormalForm f) { return f == NormalForm::Cnf ? NormalForm::Dnf : NormalForm::Cnf; };
    for (const auto& nb : neighbours) {
        for (int variant = 1; variant <= 3; ++variant) {
            Explanation e = nb;
            if (variant & 1)
                e.setForm(Part::F, flip(nb.form(Part::F)));
            if (variant & 2)
                e.setForm(Part::G, flip(nb.form(Part::G)));
            if (seen.insert(canonicalKey(e)).second)
                out.push_back(e);
        }
    }
    return out;
}

} // namespace ltlens::logic
