#pragma once
// The smallest PPO budget and state sample with which the continuous environments' tests still
// train, sample and score for real (seconds, not minutes).
#include <string>
#include <vector>

#include <QString>
#include <QStringList>

namespace ltlens::testing {

inline const std::vector<std::string> kSmallRlBudget = {
    "learner.ppo.steps=4096",    "learner.ppo.envs=4",    "learner.ppo.rollout_steps=256",
    "learner.ppo.minibatch=512", "learner.ppo.epochs=2",  "learner.ppo.replicates=1",
    "evaluation.samples=300",    "evaluation.episodes=16"};

// The same settings as ltlens-cli arguments (--set KEY=VALUE ...).
inline QStringList setArguments(const std::vector<std::string>& settings)
{
    QStringList out;
    for (const auto& s : settings)
        out << "--set" << QString::fromStdString(s);
    return out;
}

} // namespace ltlens::testing
