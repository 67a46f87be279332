#include "start_statistics.h"

#include <map>
#include <unordered_map>

namespace ltlens::search {

StartStatistics startStatistics(const std::vector<SearchTrace>& searches, const Answer& answer,
                                const std::vector<CandidateEvaluation>& evaluations)
{
    std::unordered_map<logic::CanonicalKey, const CandidateEvaluation*, logic::CanonicalKeyHash>
        byKey;
    for (const auto& e : evaluations)
        byKey.emplace(e.key, &e);
    StartStatistics out;
    std::map<logic::CanonicalKey, int> ends;
    for (const auto& t : searches) {
        if (!t.best)
            continue;
        ++out.starts;
        ++ends[*t.best];
        const auto it = byKey.find(*t.best);
        if (answer.best && it != byKey.end() &&
            (it->second->key == answer.best->key || isTwin(*it->second, *answer.best)))
            ++out.atAnswer;
    }
    out.endPoints = static_cast<int>(ends.size());
    for (const auto& [key, count] : ends)
        out.singletons += count == 1 ? 1 : 0;
    out.missEstimate =
        out.starts > 0 ? static_cast<double>(out.singletons) / static_cast<double>(out.starts) : 0.0;
    return out;
}

} // namespace ltlens::search
