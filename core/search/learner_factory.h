#pragma once

#include "experiment/experiment.h"
#include "learn/rl/learner.h"
#include "learn/soft_vi.h"

#include <memory>

namespace ltlens::search {

// The learner an experiment's learner settings describe (soft-vi, ppo or sac).
std::unique_ptr<learn::Learner> makeLearner(const LearnerConfig& config);

// Soft value iteration's settings from the experiment's learner settings.
learn::SoftViConfig softViConfig(const LearnerConfig& config);

} // namespace ltlens::search
