#include "fspa.h"

#include <algorithm>
#include <limits>

namespace ltlens::automaton {

using logic::Formula;
using logic::Part;

Fspa::Fspa(const logic::Explanation& e)
    : m_explanation(e)
{
    m_states = {{"pending", StateKind::Pending}, {"goal", StateKind::Goal}, {"trap", StateKind::Trap}};
    const Formula f = logic::partFormula(e, Part::F);
    const Formula g = logic::partFormula(e, Part::G);
    m_edges.push_back({kPending, kGoal, Formula::conjunction({f, g})});
    m_edges.push_back({kPending, kTrap, Formula::negation(g)});
    m_edges.push_back({kPending, kPending, Formula::conjunction({Formula::negation(f), g})});
    m_edges.push_back({kGoal, kGoal, g});
    m_edges.push_back({kGoal, kTrap, Formula::negation(g)});
    m_edges.push_back({kTrap, kTrap, Formula::truth()});
}

int Fspa::stepFromParts(int q, double rhoF, double rhoG)
{
    if (q == kTrap)
        return kTrap;
    if (rhoG <= 0.0)
        return kTrap;
    if (q == kGoal)
        return kGoal;
    return std::min(rhoF, rhoG) > 0.0 ? kGoal : kPending;
}

int Fspa::step(int q, std::span<const double> rho) const
{
    return stepFromParts(q, logic::partRobustness(m_explanation, Part::F, rho),
                         logic::partRobustness(m_explanation, Part::G, rho));
}

double traceRobustness(const logic::Explanation& e, const std::vector<std::vector<double>>& trace)
{
    double eventually = -std::numeric_limits<double>::infinity();
    double globally = std::numeric_limits<double>::infinity();
    for (const auto& rho : trace) {
        eventually = std::max(eventually, logic::partRobustness(e, Part::F, rho));
        globally = std::min(globally, logic::partRobustness(e, Part::G, rho));
    }
    return std::min(eventually, globally);
}

bool acceptsTrace(const Fspa& fspa, const std::vector<std::vector<double>>& trace)
{
    int q = fspa.initial();
    for (const auto& rho : trace)
        q = fspa.step(q, rho);
    return fspa.isFinal(q);
}

} // namespace ltlens::automaton
