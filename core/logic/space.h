#pragma once

#include "explanation.h"

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace ltlens::logic {

// One canonical candidate of a space.
struct ExplanationClass {
    CanonicalKey key;
    Explanation canonical;   // the representative (canonicalize of any member)
    int bitVectors = 0;      // members among the valid bit vectors
    int referenceStrings = 0; // distinct reference-format strings among them
};

// Every valid bit vector of a space, grouped into canonical classes.
class ExplanationSpace {
public:
    ExplanationSpace(SpaceOptions options, std::vector<std::string> names);

    const SpaceOptions& options() const { return m_options; }
    const std::vector<std::string>& names() const { return m_names; }

    std::int64_t bitVectorCount() const { return m_bitVectors; }
    std::int64_t stringCount() const { return m_strings; }
    int classCount() const { return static_cast<int>(m_classes.size()); }

    // Classes in a stable order: by canonical reference string.
    const std::vector<ExplanationClass>& classes() const { return m_classes; }
    std::optional<int> classIndex(const CanonicalKey& key) const;

    // Decodes bit vector number `index` (bit k of index is bit k of the vector).
    Explanation vectorAt(std::uint64_t index) const;
    std::uint64_t vectorSpace() const { return 1ULL << m_options.bitCount(); }
    std::uint64_t indexOf(const Explanation& e) const;

private:
    SpaceOptions m_options;
    std::vector<std::string> m_names;
    std::int64_t m_bitVectors = 0;
    std::int64_t m_strings = 0;
    std::vector<ExplanationClass> m_classes;
    std::unordered_map<CanonicalKey, int, CanonicalKeyHash> m_index;
};

// The paper's neighbourhood N(phi): every valid single-bit flip within the space, deduplicated by
// canonical key (first flip in bit order kept), without phi's own class.
std::vector<Explanation> neighbourhood(const Explanation& phi, const SpaceOptions& options);

// The expansion set N_exp(phi): for each neighbour, its normal-form variants (flip the form of
// phi_F, of phi_G, and of both), without phi and without N(phi) itself, deduplicated by key.
std::vector<Explanation> expansionSet(const Explanation& phi, const SpaceOptions& options);

} // namespace ltlens::logic
