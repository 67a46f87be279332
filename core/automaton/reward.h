#pragma once

#include <string>

namespace ltlens::automaton {

// The paper's product-MDP rewards, in robustness units times `scale`.
//   sparse: stay 0; enter the trap -rho(!phi_G) = rho_G (<= 0), minus trapPenalty; enter the goal
//           rho(phi_F & phi_G) = min(rho_F, rho_G) (> 0).
//   dense:  as sparse, but staying pays beta * rho(b(q, q*)), q* the best non-trap successor
//           other than q itself, i.e. beta * min(rho_F, rho_G): how far the goal edge is.
// The paper's reference code multiplies by 100; only the ratio of temperature to scale matters.
struct RewardConfig {
    enum class Kind { Sparse, Dense };
    Kind kind = Kind::Sparse;
    double scale = 1.0;
    double beta = 0.01; // the paper's dense scaling factor, in [0, 1)
    // Paid on top of rho_G on entering the trap (0: the paper). rho_G at the step that breaks
    // phi_G is as small as one step's change of a distance, so with fine time steps the paper's
    // trap reward hardly tells a formula's G part from its absence (docs/formulas.md).
    double trapPenalty = 0.0;
    // Paid when the environment ends an episode while the formula is still pending (a crash, a
    // hazard or a goal region of the environment's own): that trace never satisfied phi_F, a
    // failure like the trap. 0 (the paper) leaves such ends free, and with a negative dense
    // reward ending early then pays (docs/formulas.md).
    double endPenalty = 0.0;
};

// Reward of one product transition from `from` to `to` (automaton states of Fspa) observed on a
// state with part robustness rhoF and rhoG. Transitions out of goal or trap pay 0 (absorbing).
double transitionReward(const RewardConfig& config, int from, int to, double rhoF, double rhoG);

// Added to the transition reward when the environment ends the episode after a transition into
// automaton state `q`: -scale * endPenalty while pending, else 0.
double environmentEndReward(const RewardConfig& config, int q);

RewardConfig::Kind rewardKindFromString(const std::string& name); // "sparse" | "dense"
std::string toString(RewardConfig::Kind kind);

} // namespace ltlens::automaton
