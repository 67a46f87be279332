#pragma once

#include "ctf_model.h"
#include <ltlens/scene.h>

namespace ltlens::env::ctf {

// The grid with territories, obstacles, flags and both agents (a dead red is drawn as such).
Scene sceneOf(const CtfModel& model, const State& s);

} // namespace ltlens::env::ctf
