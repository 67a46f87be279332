#include "feature_lookup.h"

#include "util/errors.h"

#include <algorithm>

namespace ltlens::learn {

std::vector<int> featureIndices(const logic::PredicateSet& predicates,
                                const std::vector<std::string>& featureNames,
                                const std::string& environment)
{
    if (predicates.size() > 32)
        throw InputError(environment + ": at most 32 predicates, not " +
                         std::to_string(predicates.size()));
    std::vector<int> out;
    for (const auto& p : predicates.all()) {
        const auto it = std::find(featureNames.begin(), featureNames.end(), p.feature);
        if (it == featureNames.end()) {
            std::string known;
            for (const auto& n : featureNames)
                known += (known.empty() ? "" : ", ") + n;
            throw InputError("predicate '" + p.name + "': unknown feature '" + p.feature +
                             "' for " + environment + " (known: " + known + ")");
        }
        out.push_back(static_cast<int>(it - featureNames.begin()));
    }
    return out;
}

} // namespace ltlens::learn
