#pragma once

#include "env/ctf/ctf_model.h"
#include "experiment/experiment.h"

namespace ltlens::search {

// Estimates, in bytes, of what a run allocates, so that an input too large for the machine is
// refused before anything is built (docs/experiment.md, "Memory limit"). They count the arrays
// that grow with the input and leave out what stays small (code, a few megabytes of buffers).

// The exact capture-the-flag model of a map with `freeCells` free cells (2 F^2 states), its
// product with `predicates` predicates, the target's table and one candidate's soft value
// iteration with Anderson memory `andersonMemory`.
double ctfModelBytes(int freeCells, int predicates, int andersonMemory);
// One PPO training: both networks with their gradients and Adam moments, the rollout buffers
// and a minibatch's activations. `inputs` is the networks' input size.
double ppoBytes(const learn::PpoConfig& c, int inputs, int actions, bool discrete);
// One SAC training: actor, two critics and their targets, Adam moments, the replay buffer and a
// batch's activations.
double sacBytes(const learn::SacConfig& c, int inputs, int actions);

// InputError over memoryLimit(), naming the file and the field: the capture-the-flag model of
// `map` (ctf only; nullptr: no model is built), the RL learners' networks and buffers (the
// candidates' learner and the target's) and the evaluation's state samples.
void requireRunMemory(const Experiment& experiment, const env::ctf::Map* map);

} // namespace ltlens::search
