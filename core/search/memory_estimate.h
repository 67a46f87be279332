#pragma once

#include "experiment/experiment.h"

#include <functional>
#include <string>
#include <vector>

namespace ltlens::search {

// Estimates, in bytes, of what a run allocates, so that an input too large for the machine is
// refused before anything is built (docs/experiment.md, "Memory limit"). They count the arrays
// that grow with the input and leave out what stays small (code, a few megabytes of buffers).

// One PPO training: both networks with their gradients and Adam moments, the rollout buffers
// and a minibatch's activations. `inputs` is the networks' input size.
double ppoBytes(const learn::PpoConfig& c, int inputs, int actions, bool discrete);
// One SAC training: actor, two critics and their targets, Adam moments, the replay buffer and a
// batch's activations.
double sacBytes(const learn::SacConfig& c, int inputs, int actions);

// A part of a run that an environment's exact path allocates (its model, the product, a solve).
struct MemoryPart {
    std::string where; // the file or field a user changes to shrink it
    std::string what;
    double bytes = 0.0;
};

// InputError over memoryLimit(), naming the file and the field: an exact model's parts
// (`exactParts`), the RL learners' networks and buffers (the candidates' learner and the
// target's) and the evaluation's state samples. `learnerInputs` (optional) gives a learner's
// network input size where its input features are not the observation.
void requireRunMemory(const Experiment& experiment, const std::vector<MemoryPart>& exactParts = {},
                      const std::function<int(const LearnerConfig&)>& learnerInputs = {});

} // namespace ltlens::search
