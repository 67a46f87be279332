#include "ctf_model.h"

namespace ltlens::env::ctf {

namespace {

// Inverse-CDF sampling; the last entry absorbs rounding so that a draw never falls off the end.
template <typename Range, typename Weight>
size_t sampleIndex(const Range& entries, Weight weight, std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const double u = uniform(rng);
    double cumulative = 0.0;
    size_t k = 0;
    for (const auto& e : entries) {
        cumulative += weight(e);
        if (u < cumulative)
            return k;
        ++k;
    }
    return entries.size() - 1;
}

} // namespace

State CtfSimulator::reset(std::mt19937_64& rng) const
{
    const auto& initial = m_model.initialDistribution();
    const size_t k = sampleIndex(
        initial, [](const auto& e) { return e.second; }, rng);
    return m_model.state(initial[k].first);
}

CtfSimulator::Step CtfSimulator::step(const State& s, int action, std::mt19937_64& rng) const
{
    Step out;
    out.next = s;
    if (s.redAlive) {
        const auto moves = m_model.redMoves(s.red);
        out.next.red = moves[sampleIndex(
                                 moves, [](const auto& m) { return m.probability; }, rng)]
                           .to;
    }
    out.next.blue = m_model.blueMove(s.blue, action);
    if (out.next.redAlive && m_model.battle(out.next.blue, out.next.red)) {
        std::uniform_real_distribution<double> uniform(0.0, 1.0);
        if (uniform(rng) < m_model.blueWinProbability(out.next.blue))
            out.next.redAlive = false;
        else
            out.blueDead = true;
    }
    return out;
}

} // namespace ltlens::env::ctf
