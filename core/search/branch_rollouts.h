#pragma once

// The target's Q-values on a simulator, for the optimality gap (docs/method.md, "The optimality
// gap on simulators"), estimated by branching: from each sampled state the simulator takes one
// action of a set of atoms (every action of a discrete task, actions drawn around the target's
// own for a box task), then the target acts, with its stochastic action, until the episode ends.
// The branches are kept as the feature values after every step, like the fidelity episodes: a
// candidate's reward and termination are read off them by running its automaton, so nothing is
// simulated per candidate.

#include "learn/rl/product_task.h"
#include "policy/policy_file.h"

#include <Eigen/Core>
#include <cstdint>
#include <stop_token>
#include <string>
#include <vector>

namespace ltlens::search {

struct SampledStates;

// Box tasks compare the target's improvement step with this reference measure before clipping:
// per dimension a normal distribution of this standard deviation around 0. It is proper (a
// uniform measure on the real line is not), covers the executed box [-1, 1], and is the
// distribution a PPO policy starts from.
inline constexpr double kGapReferenceStd = 1.0;

struct BranchSettings {
    int boxActions = 8; // atoms per state of a box task; a discrete task branches on every action
    int replicates = 3; // independent sets of atoms and branches, for the estimate's spread
    int rollouts = 4;   // branches per atom, averaged: the Q-value of an atom is their mean
    std::uint64_t seed = 0;
};

// Branch b = ((replicate * states + i) * atoms + k) * rollouts + m starts at sampled state
// sampleIndex[i] with atom k of replicate `replicate`.
struct BranchRecording {
    int states = 0, atoms = 0, replicates = 0, rollouts = 0, featureCount = 0, actionDim = 0;
    std::vector<int> sampleIndex;
    std::vector<std::int64_t> rowStart; // branch b's rows: [rowStart[b], rowStart[b + 1])
    std::vector<double> features;       // per row, the feature values after that step
    // Per row: what the target pays to the regulariser where it acts next, KL(target(.|s) ||
    // reference); 0 on a branch's last row, where nobody acts.
    std::vector<double> regulariser;
    std::vector<std::uint8_t> envEnded; // per branch: the environment ended its last step
    // Per (replicate * states + i) row and atom: the log of the atom's weight under the
    // reference measure (for the improved policy's normaliser) and its weight in the target's
    // expectations (summing to 1); per row, KL(target || reference).
    Eigen::ArrayXXd logBase, targetWeight;
    Eigen::ArrayXd targetToReference;
    // Box tasks: the atoms' actions before clipping, one row per (row, atom).
    Eigen::MatrixXd atomActions;

    std::int64_t branchCount() const { return static_cast<std::int64_t>(envEnded.size()); }
    std::int64_t rowCount() const { return static_cast<std::int64_t>(regulariser.size()); }
};

// The gap compares the target's action probabilities with the improvement step's, so a box
// target must give a density: InputError naming `file` for a log-std below kMinGapLogStd or not
// finite (a deterministic policy) at any of these rows.
inline constexpr double kMinGapLogStd = -20.0;
void requireActionDensity(const policy::GaussianBatch& target, const std::string& file);

// Branches from `states` (indices into `sample`), the target continuing on `continuation` (the
// task whose ends end a branch: the environment's, the time limit, the target's own formula
// where the environment shows its automaton). Deterministic given the seed. Cancelled when
// `stop` is requested.
BranchRecording recordBranches(const policy::TorchScriptPolicy& target,
                               const learn::ProductTask& continuation, const SampledStates& sample,
                               const std::vector<int>& states, const BranchSettings& settings,
                               std::stop_token stop = {});

// Per branch, the target's discounted reward under `candidate`'s reward and termination, and its
// discounted regulariser (negative). A branch that ends before the candidate's verdict (time
// limit, the target's own formula) is cut there, without a bootstrap.
struct BranchReturns {
    std::vector<double> reward, regulariser;
};
BranchReturns branchReturns(const BranchRecording& recording, const learn::ProductTask& candidate,
                            double gamma);

// Per (replicate * states + i) row and atom, the Q-values Q_r and Q_k: the mean over the atom's
// branches m in [firstRollout, endRollout).
struct BranchValues {
    Eigen::ArrayXXd reward, regulariser;
};
BranchValues branchValues(const BranchRecording& recording, const BranchReturns& returns,
                          int firstRollout, int endRollout);

} // namespace ltlens::search
