#pragma once

// Behavioural fidelity on simulator environments (docs/method.md): episodes are rolled out once,
// kept as the feature values after every policy step, and any candidate's formula is then judged
// on them by running its automaton over the rows. Nothing is simulated again per candidate, so
// screening every class of a space takes seconds.

#include "learn/rl/product_task.h"
#include "policy/policy_file.h"

#include <Eigen/Core>
#include <cstdint>
#include <stop_token>
#include <vector>

namespace ltlens::search {

struct RecordedEpisodes {
    // Per episode: one row per policy step, the features after it (the automaton reads states
    // after steps, never the initial one). Episodes end where `task` ends them.
    std::vector<Eigen::MatrixXd> steps;
    std::vector<std::uint8_t> envEnded; // per episode: the environment ended its last step
    int size() const { return static_cast<int>(steps.size()); }
};

// `episodes` episodes of the policy's deterministic action (Gaussian mean, most likely action),
// as candidates' own episodes are rolled out.
RecordedEpisodes recordPolicyEpisodes(const policy::TorchScriptPolicy& policy,
                                      const learn::ProductTask& task, int episodes,
                                      std::uint64_t seed, std::stop_token stop = {});
// The same with uniform random actions.
RecordedEpisodes recordUniformEpisodes(const learn::ProductTask& task, int episodes,
                                       std::uint64_t seed, std::stop_token stop = {});

// The fraction of the episodes that satisfy `withSpec`'s formula: its automaton reaches goal
// (F reached before any G violation) within the episode. 0 for no episodes.
double satisfactionRate(const RecordedEpisodes& recorded, const learn::ProductTask& withSpec);

// The episodes' statistics on `withSpec`'s product, as if they had been rolled out there: each
// ends at the formula's verdict (or where it ended), and earns the product's rewards.
struct RecordedReturns {
    double meanReturn = 0.0;
    double goalProbability = 0.0;
    double trapProbability = 0.0; // the trap, or the environment ended it first
    double meanLength = 0.0;
};
RecordedReturns recordedReturns(const RecordedEpisodes& recorded,
                                const learn::ProductTask& withSpec);

} // namespace ltlens::search
