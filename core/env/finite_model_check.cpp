#include "env/finite_model_check.h"

#include "util/errors.h"

#include <cmath>
#include <string>

namespace ltlens::env {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& message)
{
    throw InputError(where + ": finite model: " + message);
}

void validateRows(const FiniteModel& m, const std::string& where)
{
    for (size_t r = 0; r + 1 < m.rowStart.size(); ++r) {
        const auto s = static_cast<int>(r / static_cast<size_t>(m.actionCount));
        const std::string row = "state " + std::to_string(s) + ", action " +
                                std::to_string(r % static_cast<size_t>(m.actionCount));
        const auto begin = m.rowStart[r], end = m.rowStart[r + 1];
        if (begin > end || end > static_cast<std::int64_t>(m.next.size()))
            fail(where, "rowStart[" + std::to_string(r) + "]: offsets must grow within next");
        if (m.terminal[static_cast<size_t>(s)] && end > begin)
            fail(where, row + ": a terminal state has outgoing mass");
        if (!m.terminal[static_cast<size_t>(s)] && end == begin)
            fail(where, row + ": a state that is not terminal has no successors");
        double sum = 0.0;
        for (auto k = begin; k < end; ++k) {
            const double p = m.probability[static_cast<size_t>(k)];
            const auto next = m.next[static_cast<size_t>(k)];
            if (!(p >= 0.0))
                fail(where, row + ": probability " + std::to_string(p) + " is negative or NaN");
            if (next < -1 || next >= m.stateCount)
                fail(where, row + ": successor " + std::to_string(next) + " is outside [-1, " +
                                std::to_string(m.stateCount) + ")");
            sum += p;
        }
        if (end > begin && std::abs(sum - 1.0) > 1e-9)
            fail(where, row + ": the probabilities sum to " + std::to_string(sum) + ", not 1");
    }
}

} // namespace

void validateFiniteModel(const FiniteModel& m, int featureCount, const std::string& where)
{
    if (m.stateCount < 1 || m.actionCount < 1)
        fail(where, "stateCount and actionCount must be positive");
    const auto rows = static_cast<size_t>(m.stateCount) * static_cast<size_t>(m.actionCount);
    if (m.rowStart.size() != rows + 1 || m.rowStart.front() != 0)
        fail(where, "rowStart has " + std::to_string(m.rowStart.size()) + " entries, expected " +
                        std::to_string(rows + 1) + " starting at 0");
    if (m.next.size() != m.probability.size())
        fail(where, "next and probability differ in size");
    if (m.terminal.size() != static_cast<size_t>(m.stateCount))
        fail(where, "terminal has " + std::to_string(m.terminal.size()) + " entries, expected " +
                        std::to_string(m.stateCount));
    if (m.featureCount != featureCount ||
        m.featureValues.size() != static_cast<size_t>(m.stateCount) * featureCount)
        fail(where, "featureValues must hold " + std::to_string(featureCount) +
                        " features per state (the environment's features)");
    for (size_t k = 0; k < m.featureValues.size(); ++k)
        if (std::isnan(m.featureValues[k]))
            fail(where, "feature " + std::to_string(k % static_cast<size_t>(featureCount)) +
                            " of state " + std::to_string(k / static_cast<size_t>(featureCount)) +
                            " is NaN");
    if (m.horizon < 1)
        fail(where, "horizon must be at least 1");
    double initial = 0.0;
    for (const auto& [s, p] : m.initial) {
        if (s < 0 || s >= m.stateCount || !(p >= 0.0))
            fail(where, "initial: state " + std::to_string(s) + " with probability " +
                            std::to_string(p));
        initial += p;
    }
    if (std::abs(initial - 1.0) > 1e-9)
        fail(where, "initial: the probabilities sum to " + std::to_string(initial) + ", not 1");
    validateRows(m, where);
}

} // namespace ltlens::env
