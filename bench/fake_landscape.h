#pragma once

// A deterministic stand-in for the capture-the-flag evaluator, for widget benchmarks and
// screenshots: wKL grows with the truth-table distance to a target formula (so neighbours have
// similar values, as in a real landscape) times a hash-based jitter; the return falls with the
// distance, so far-off candidates fail the filter.
#include "logic/explanation.h"
#include "logic/printers.h"
#include "logic/space.h"
#include "search/evaluation.h"
#include "search/local_search.h"

#include <bit>
#include <cmath>
#include <map>
#include <vector>

namespace ltlens::fake {

inline std::vector<std::string> ctfNames()
{
    return {"psi_ba_ra", "psi_ba_rf", "psi_ba_bt", "psi_ra_bf"};
}

// ◇(ψ_ba_rf ∧ ¬ψ_ra_bf) ∧ □(¬ψ_ba_ra ∨ ψ_ba_bt), the shape of the paper's answers.
inline logic::Explanation ctfTarget()
{
    logic::Explanation e(4);
    e.setPart(1, logic::Part::F);
    e.setPart(3, logic::Part::F);
    e.setNegated(3, true);
    e.setForm(logic::Part::F, logic::NormalForm::Dnf);
    e.setPart(0, logic::Part::G);
    e.setNegated(0, true);
    e.setPart(2, logic::Part::G);
    e.setForm(logic::Part::G, logic::NormalForm::Cnf);
    return logic::canonicalize(e);
}

class Landscape {
public:
    Landscape(std::vector<std::string> names, const logic::Explanation& target)
        : m_names(std::move(names))
        , m_f(logic::truthTable(target, logic::Part::F))
        , m_g(logic::truthTable(target, logic::Part::G))
    {}

    search::CandidateEvaluation evaluate(const logic::Explanation& e) const
    {
        search::CandidateEvaluation c;
        c.canonical = logic::canonicalize(e);
        c.key = logic::canonicalKey(c.canonical);
        c.spec = logic::toReference(c.canonical, m_names);
        const int bits = 2 << e.predicateCount();
        const double distance =
            static_cast<double>(
                std::popcount(logic::truthTable(c.canonical, logic::Part::F) ^ m_f) +
                std::popcount(logic::truthTable(c.canonical, logic::Part::G) ^ m_g)) /
            bits;
        c.wkl = 1e-3 * std::pow(10.0, 3.4 * distance) * (0.75 + 0.5 * jitter(c.key, 1));
        c.utility = -c.wkl;
        c.expectedReturn = 0.95 - 1.3 * distance + 0.4 * (jitter(c.key, 2) - 0.5);
        c.passedFilter = c.expectedReturn > 0.2;
        c.learner = "fake";
        return c;
    }

private:
    static double jitter(const logic::CanonicalKey& key, std::uint64_t salt)
    {
        std::uint64_t x = key.f * 0x9E3779B97F4A7C15ULL ^ (key.g + salt) * 0xC2B2AE3D27D4EB4FULL;
        x ^= x >> 31;
        x *= 0xBF58476D1CE4E5B9ULL;
        x ^= x >> 29;
        return static_cast<double>(x >> 11) / static_cast<double>(1ULL << 53);
    }

    std::vector<std::string> m_names;
    std::uint64_t m_f;
    std::uint64_t m_g;
};

// One recorded step with its evaluations, as a GUI would receive it.
struct RecordedStep {
    int start = 0;
    search::StepRecord step;
    std::vector<search::CandidateEvaluation> candidates;
};

struct RecordedSearch {
    std::vector<RecordedStep> steps;
    std::vector<search::SearchTrace> traces;
};

// Runs the real local search (Algorithms 1 and 2) over the fake landscape.
inline RecordedSearch recordSearches(const logic::ExplanationSpace& space,
                                     const Landscape& landscape,
                                     const std::vector<int>& startClasses)
{
    RecordedSearch out;
    std::map<logic::CanonicalKey, search::CandidateEvaluation> seen;
    search::LocalSearchOptions options;
    options.space = space.options();
    const search::BatchEvaluator batch = [&](const std::vector<logic::Explanation>& xs,
                                             const logic::Explanation&, std::stop_token) {
        std::vector<search::CandidateEvaluation> results;
        for (const auto& x : xs) {
            results.push_back(landscape.evaluate(x));
            seen[results.back().key] = results.back();
        }
        return results;
    };
    for (size_t s = 0; s < startClasses.size(); ++s) {
        const int start = static_cast<int>(s);
        const auto listener = [&](const search::SearchTrace&, const search::StepRecord& step) {
            RecordedStep recorded{start, step, {}};
            for (const auto& key : step.candidates)
                recorded.candidates.push_back(seen.at(key));
            out.steps.push_back(std::move(recorded));
        };
        const auto& startNode = space.classes()[static_cast<size_t>(startClasses[s])].canonical;
        out.traces.push_back(search::runLocalSearch(start, startNode, options, batch, listener));
    }
    return out;
}

} // namespace ltlens::fake
