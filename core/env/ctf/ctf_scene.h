#pragma once

#include "ctf_model.h"
#include <ltlens/scene.h>

#include <string>

namespace ltlens::env::ctf {

// The grid with territories, obstacles, flags and both agents (a dead red is drawn as such).
Scene sceneOf(const CtfModel& model, const State& s);

// "b(row,col) r(row,col)", with " dead" once red is dead: a state's line in the states table.
std::string stateCaption(const CtfModel& model, const State& s);

} // namespace ltlens::env::ctf
