#include "rollouts.h"

#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

namespace ltlens::search {

namespace {

constexpr int kBatch = 16; // environments stepped side by side, one forward for all

} // namespace

void PolicyActions::compute(const policy::ObservationBatch& obs)
{
    if (m_discrete)
        m_logProbs = m_policy.logProbabilities(obs);
    else
        m_gaussian = m_policy.gaussian(obs);
}

void PolicyActions::write(int k, std::span<float> action, std::mt19937_64&)
{
    if (m_discrete) {
        Eigen::Index best = 0;
        m_logProbs.row(k).maxCoeff(&best);
        action[0] = static_cast<float>(best);
        return;
    }
    // A squashing policy (SAC) executes tanh of its Gaussian's sample, not the clipped sample.
    const bool squash = m_policy.info().squash;
    for (size_t d = 0; d < action.size(); ++d) {
        const double mean = m_gaussian.mean(k, static_cast<Eigen::Index>(d));
        action[d] = static_cast<float>(squash ? std::tanh(mean) : mean);
    }
}

void UniformActions::write(int, std::span<float> action, std::mt19937_64& rng)
{
    if (m_space.discrete()) {
        std::uniform_int_distribution<int> pick(0, std::max(1, m_space.size) - 1);
        action[0] = static_cast<float>(pick(rng));
        return;
    }
    std::uniform_real_distribution<float> pick(-1.0f, 1.0f);
    for (float& a : action)
        a = pick(rng);
}

void rollOut(ActionSource& actions, const learn::ProductTask& task, std::mt19937_64& rng,
             const RolloutVisit& visit, const RolloutFinished& finished,
             const std::function<bool()>& enough, std::stop_token stop)
{
    const int obsDim = task.obsDim();
    const learn::ActionSpace space = task.actionSpace();
    std::vector<std::unique_ptr<learn::ProductEnv>> envs;
    policy::ObservationBatch obs(kBatch, obsDim);
    std::vector<double> returns(kBatch, 0.0);
    for (int k = 0; k < kBatch; ++k) {
        envs.push_back(std::make_unique<learn::ProductEnv>(task));
        envs.back()->reset(rng, std::span<float>(obs.row(k).data(), static_cast<size_t>(obsDim)));
    }
    std::vector<bool> running(kBatch, true);
    std::vector<float> action(space.discrete() ? 1 : static_cast<size_t>(space.size));
    while (std::any_of(running.begin(), running.end(), [](bool r) { return r; })) {
        // Once per batched step: a million sampled states or episodes take minutes.
        if (stop.stop_requested())
            throw Cancelled();
        actions.compute(obs);
        for (int k = 0; k < kBatch; ++k) {
            const auto i = static_cast<size_t>(k);
            if (!running[i])
                continue;
            learn::ProductEnv& env = *envs[i];
            const auto obsRow = std::span<float>(obs.row(k).data(), static_cast<size_t>(obsDim));
            if (visit)
                visit(k, env, obsRow);
            actions.write(k, action, rng);
            const auto step = env.step(action, rng, obsRow);
            returns[i] += step.reward;
            if (step.terminated || step.truncated) {
                finished(k, env, returns[i]);
                returns[i] = 0.0;
                if (enough())
                    running[i] = false;
                else
                    env.reset(rng, obsRow);
            }
        }
    }
}

} // namespace ltlens::search
