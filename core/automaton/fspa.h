#pragma once

#include "logic/explanation.h"
#include "logic/formula.h"

#include <span>
#include <string>
#include <vector>

namespace ltlens::automaton {

enum class StateKind { Pending, Goal, Trap };

struct FspaState {
    std::string name;
    StateKind kind;
};

struct FspaEdge {
    int from;
    int to;
    logic::Formula guard;
};

// The finite state predicate automaton of F(phi_F) & G(phi_G) with propositional parts:
//   pending --phi_F & phi_G--> goal, pending --!phi_G--> trap, pending --!phi_F & phi_G--> pending,
//   goal --phi_G--> goal, goal --!phi_G--> trap, trap --true--> trap.
// Tie rule (rho = 0): a guard holds iff its robustness is > 0, and edges are tried in the order
// goal, trap, stay, where the trap edge is taken whenever phi_G does not hold (rho_G <= 0). This
// keeps the automaton deterministic and complete at ties, where both psi and !psi are false.
class Fspa {
public:
    static constexpr int kPending = 0;
    static constexpr int kGoal = 1;
    static constexpr int kTrap = 2;

    explicit Fspa(const logic::Explanation& e);

    const std::vector<FspaState>& states() const { return m_states; }
    const std::vector<FspaEdge>& edges() const { return m_edges; }
    int initial() const { return kPending; }
    bool isFinal(int q) const { return q == kGoal; }
    bool isTrap(int q) const { return q == kTrap; }
    const logic::Explanation& explanation() const { return m_explanation; }

    // Next automaton state after observing a state whose predicate robustness values are rho.
    int step(int q, std::span<const double> rho) const;
    // The same from the parts' robustness values.
    static int stepFromParts(int q, double rhoF, double rhoG);

private:
    logic::Explanation m_explanation;
    std::vector<FspaState> m_states;
    std::vector<FspaEdge> m_edges;
};

// Robustness of F(phi_F) & G(phi_G) on a finite trace (rho[t][i] = robustness of predicate i at
// step t): min(max_t rho_F(s_t), min_t rho_G(s_t)).
double traceRobustness(const logic::Explanation& e, const std::vector<std::vector<double>>& trace);

// The automaton's verdict on a trace: in the goal state after the last step.
bool acceptsTrace(const Fspa& fspa, const std::vector<std::vector<double>>& trace);

} // namespace ltlens::automaton
