#include "plausible_set.h"

#include <algorithm>
#include <set>

namespace ltlens::search {

namespace {

PlausibleSet byNearTies(const std::vector<CandidateEvaluation>& nearTies)
{
    PlausibleSet out;
    for (const auto& e : nearTies)
        out.members.push_back({e, replicateSummary(e), std::numeric_limits<double>::quiet_NaN()});
    return out;
}

} // namespace

bool PlausibleSet::contains(const logic::CanonicalKey& key) const
{
    return std::any_of(members.begin(), members.end(),
                       [&](const PlausibleMember& m) { return m.evaluation.key == key; });
}

const char* plausibleRuleName(PlausibleRule rule)
{
    return rule == PlausibleRule::Replicates ? "replicates" : "near-ties";
}

PlausibleSet plausibleSetOf(const std::vector<CandidateEvaluation>& evaluations,
                            const std::vector<CandidateEvaluation>& nearTies)
{
    std::vector<PlausibleMember> passed;
    std::set<logic::CanonicalKey> seen;
    for (const auto& e : evaluations) {
        if (!e.passedFilter || !seen.insert(e.key).second)
            continue;
        passed.push_back({e, replicateSummary(e), std::numeric_limits<double>::quiet_NaN()});
        if (!passed.back().replicates.hasSpread())
            return byNearTies(nearTies);
    }
    if (passed.empty())
        return byNearTies(nearTies);
    // The reference is the lowest mean (ties: the canonical string, so that the set does not
    // depend on the order of evaluation).
    const auto lower = [](const PlausibleMember& a, const PlausibleMember& b) {
        if (a.replicates.mean != b.replicates.mean)
            return a.replicates.mean < b.replicates.mean;
        return a.evaluation.spec < b.evaluation.spec;
    };
    std::sort(passed.begin(), passed.end(), lower);
    const ReplicateSummary& reference = passed.front().replicates;
    std::vector<size_t> tested;
    for (size_t i = 1; i < passed.size(); ++i) {
        passed[i].p = welchWorseP(reference, passed[i].replicates);
        tested.push_back(i);
    }
    // Holm's step-down: reject in order of p while p_(k) <= alpha / (m - k); the first that is
    // not rejected and every later one stay plausible.
    std::stable_sort(tested.begin(), tested.end(),
                     [&](size_t a, size_t b) { return passed[a].p < passed[b].p; });
    std::vector<bool> rejected(passed.size(), false);
    const double m = static_cast<double>(tested.size());
    for (size_t k = 0; k < tested.size(); ++k) {
        if (passed[tested[k]].p > kPlausibleAlpha / (m - static_cast<double>(k)))
            break;
        rejected[tested[k]] = true;
    }
    PlausibleSet out;
    out.rule = PlausibleRule::Replicates;
    for (size_t i = 0; i < passed.size(); ++i)
        if (!rejected[i])
            out.members.push_back(std::move(passed[i]));
    return out;
}

} // namespace ltlens::search
