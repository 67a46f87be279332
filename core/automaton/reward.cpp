#include "reward.h"

#include "fspa.h"
#include "util/errors.h"

#include <algorithm>

namespace ltlens::automaton {

double transitionReward(const RewardConfig& config, int from, int to, double rhoF, double rhoG)
{
    if (from != Fspa::kPending)
        return 0.0;
    if (to == Fspa::kGoal)
        return config.scale * std::min(rhoF, rhoG);
    if (to == Fspa::kTrap)
        return config.scale * (rhoG - config.trapPenalty);
    if (config.kind == RewardConfig::Kind::Dense)
        return config.scale * config.beta * std::min(rhoF, rhoG);
    return 0.0;
}

double environmentEndReward(const RewardConfig& config, int q)
{
    return q == Fspa::kPending ? -config.scale * config.endPenalty : 0.0;
}

RewardConfig::Kind rewardKindFromString(const std::string& name)
{
    if (name == "sparse")
        return RewardConfig::Kind::Sparse;
    if (name == "dense")
        return RewardConfig::Kind::Dense;
    throw InputError("unknown reward kind '" + name + "' (known: sparse, dense)");
}

std::string toString(RewardConfig::Kind kind)
{
    return kind == RewardConfig::Kind::Dense ? "dense" : "sparse";
}

} // namespace ltlens::automaton
