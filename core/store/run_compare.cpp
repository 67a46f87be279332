#include "run_compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

namespace ltlens::store {

double kendallTau(const std::vector<double>& a, const std::vector<double>& b)
{
    const size_t n = std::min(a.size(), b.size());
    double concordant = 0.0, discordant = 0.0, tiesA = 0.0, tiesB = 0.0;
    for (size_t i = 0; i < n; ++i)
        for (size_t j = i + 1; j < n; ++j) {
            const double da = a[i] - a[j], db = b[i] - b[j];
            if (da == 0.0 && db == 0.0)
                continue;
            if (da == 0.0)
                tiesA += 1.0;
            else if (db == 0.0)
                tiesB += 1.0;
            else if ((da > 0.0) == (db > 0.0))
                concordant += 1.0;
            else
                discordant += 1.0;
        }
    const double denominator =
        std::sqrt((concordant + discordant + tiesA) * (concordant + discordant + tiesB));
    if (n < 2 || denominator == 0.0)
        return std::numeric_limits<double>::quiet_NaN();
    return (concordant - discordant) / denominator;
}

std::vector<logic::CanonicalKey> plausibleSet(const RunResult& run)
{
    std::vector<logic::CanonicalKey> keys;
    for (const auto& m : run.answer.plausible.members)
        keys.push_back(m.evaluation.key);
    if (keys.empty() && run.answer.best)
        keys.push_back(run.answer.best->key);
    return keys;
}

namespace {

bool contains(const std::vector<logic::CanonicalKey>& keys, const logic::CanonicalKey& key)
{
    return std::find(keys.begin(), keys.end(), key) != keys.end();
}

RunPair comparePair(const std::vector<RunResult>& runs, int i, int k)
{
    const RunResult &a = runs[static_cast<size_t>(i)], &b = runs[static_cast<size_t>(k)];
    std::unordered_map<logic::CanonicalKey, double, logic::CanonicalKeyHash> wklOfB;
    for (const auto& e : b.evaluations)
        wklOfB.emplace(e.key, e.rankedScore());
    RunPair p;
    p.first = i;
    p.second = k;
    std::vector<double> x, y;
    double total = 0.0;
    for (const auto& e : a.evaluations) {
        const auto it = wklOfB.find(e.key);
        if (it == wklOfB.end())
            continue;
        x.push_back(e.rankedScore());
        y.push_back(it->second);
        const double d = std::abs(e.rankedScore() - it->second);
        p.maxDifference = std::max(p.maxDifference, d);
        total += d;
    }
    p.common = static_cast<int>(x.size());
    p.meanDifference = x.empty() ? 0.0 : total / static_cast<double>(x.size());
    p.tau = kendallTau(x, y);
    p.firstInSecond = a.answer.best && contains(plausibleSet(b), a.answer.best->key);
    p.secondInFirst = b.answer.best && contains(plausibleSet(a), b.answer.best->key);
    return p;
}

} // namespace

RunComparison compareRuns(const std::vector<RunResult>& runs)
{
    RunComparison out;
    for (int i = 0; i < static_cast<int>(runs.size()); ++i)
        for (int k = i + 1; k < static_cast<int>(runs.size()); ++k)
            out.pairs.push_back(comparePair(runs, i, k));
    return out;
}

std::string experimentDifference(const RunResult& a, const RunResult& b)
{
    if (a.experiment.value("predicates", nlohmann::json()) !=
        b.experiment.value("predicates", nlohmann::json()))
        return "the predicates differ";
    if (a.experiment.value("environment", nlohmann::json()) !=
        b.experiment.value("environment", nlohmann::json()))
        return "the environments differ";
    if (a.targetDescription != b.targetDescription)
        return "the targets differ ('" + a.targetDescription + "' and '" + b.targetDescription +
               "')";
    return {};
}

namespace {

// Leaves of a JSON object by dotted path; arrays are leaves (their elements have no names).
void flatten(const nlohmann::json& j, const std::string& path,
             std::map<std::string, nlohmann::json>& out)
{
    if (j.is_object() && !j.empty()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            flatten(it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
        return;
    }
    out[path] = j;
}

} // namespace

std::vector<std::string> settingDifferences(const RunResult& reference, const RunResult& run)
{
    std::map<std::string, nlohmann::json> a, b;
    flatten(reference.experiment, "", a);
    flatten(run.experiment, "", b);
    a.erase("name");
    b.erase("name");
    std::vector<std::string> out;
    for (const auto& [path, value] : b) {
        const auto it = a.find(path);
        if (it == a.end() || it->second != value)
            out.push_back(path + " = " + value.dump());
    }
    for (const auto& [path, value] : a)
        if (!b.count(path))
            out.push_back(path + " unset");
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<CandidateAcrossRuns> candidatesAcrossRuns(const std::vector<RunResult>& runs)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::unordered_map<logic::CanonicalKey, size_t, logic::CanonicalKeyHash> row;
    std::vector<CandidateAcrossRuns> out;
    for (size_t r = 0; r < runs.size(); ++r) {
        const auto plausible = plausibleSet(runs[r]);
        for (const auto& e : runs[r].evaluations) {
            auto [it, added] = row.emplace(e.key, out.size());
            if (added) {
                CandidateAcrossRuns c;
                c.key = e.key;
                c.canonical = e.canonical;
                c.spec = e.spec;
                c.wkl.assign(runs.size(), nan);
                c.plausible.assign(runs.size(), false);
                out.push_back(std::move(c));
            }
            auto& c = out[it->second];
            c.wkl[r] = e.rankedScore();
            c.plausible[r] = contains(plausible, e.key);
        }
    }
    for (auto& c : out) {
        double sum = 0.0, low = std::numeric_limits<double>::infinity(), high = -low;
        int n = 0;
        for (const double w : c.wkl)
            if (!std::isnan(w)) {
                sum += w;
                low = std::min(low, w);
                high = std::max(high, w);
                ++n;
            }
        c.meanWkl = sum / n;
        c.spread = high - low;
    }
    std::sort(out.begin(), out.end(),
              [](const CandidateAcrossRuns& x, const CandidateAcrossRuns& y) {
                  if (x.meanWkl != y.meanWkl)
                      return x.meanWkl < y.meanWkl;
                  return x.spec < y.spec;
              });
    return out;
}

} // namespace ltlens::store
