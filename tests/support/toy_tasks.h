#pragma once
// Small tasks with known solutions for the RL learners' tests.

#include "learn/rl/rl_task.h"

#include <algorithm>
#include <cmath>

namespace ltlens::testing {

// Cells 0..5 on a line, start at 0. Actions: 0 left, 1 right, 2 stay. Reaching cell 5 pays 1 and
// ends the episode; 30 steps at most. Observation: [cell / 5].
class ChainTask : public learn::RlTask {
public:
    static constexpr int kCells = 6;
    std::string envName() const override { return "chain"; }
    int obsDim() const override { return 1; }
    learn::ActionSpace actionSpace() const override
    {
        return {learn::ActionSpace::Kind::Discrete, 3, {}};
    }
    int maxEpisodeSteps() const override { return 30; }
    std::unique_ptr<learn::RlEnv> makeEnv() const override { return std::make_unique<Env>(); }
    // "onehot": the cell as a one-hot vector of kCells entries.
    std::optional<learn::InputFeatures> inputFeatures(const std::string& name) const override
    {
        if (name != "onehot")
            return std::nullopt;
        return learn::InputFeatures{
            "onehot", kCells,
            "    cell = torch.clamp(torch.round(obs[:, 0] * 5.0), 0, 5).long()\n"
            "    return (cell.unsqueeze(1) == torch.arange(6).unsqueeze(0))"
            ".float()\n"};
    }

private:
    struct Env : learn::RlEnv {
        int x = 0, t = 0;
        void reset(std::mt19937_64&, std::span<float> obs) override
        {
            x = 0;
            t = 0;
            obs[0] = 0.0f;
        }
        Step step(std::span<const float> a, std::mt19937_64&, std::span<float> obs) override
        {
            const int action = static_cast<int>(a[0]);
            x = std::clamp(x + (action == 0 ? -1 : action == 1 ? 1 : 0), 0, kCells - 1);
            ++t;
            Step s;
            s.terminated = x == kCells - 1;
            s.reward = s.terminated ? 1.0 : 0.0;
            s.truncated = !s.terminated && t >= 30;
            obs[0] = static_cast<float>(x) / (kCells - 1);
            return s;
        }
    };
};

// A point on [-1, 1] starting near 0; the action in [-1, 1] moves it by 0.25 a. Getting within
// 0.1 of 0.8 pays 1 and ends the episode; every step costs 0.01; 40 steps at most. Obs: [x].
class ReachTask : public learn::RlTask {
public:
    std::string envName() const override { return "reach"; }
    int obsDim() const override { return 1; }
    learn::ActionSpace actionSpace() const override { return {learn::ActionSpace::Kind::Box, 1, {}}; }
    int maxEpisodeSteps() const override { return 40; }
    std::unique_ptr<learn::RlEnv> makeEnv() const override { return std::make_unique<Env>(); }

private:
    struct Env : learn::RlEnv {
        float x = 0.0f;
        int t = 0;
        void reset(std::mt19937_64& rng, std::span<float> obs) override
        {
            x = std::uniform_real_distribution<float>(-0.2f, 0.2f)(rng);
            t = 0;
            obs[0] = x;
        }
        Step step(std::span<const float> a, std::mt19937_64&, std::span<float> obs) override
        {
            x = std::clamp(x + 0.25f * std::clamp(a[0], -1.0f, 1.0f), -1.0f, 1.0f);
            ++t;
            Step s;
            s.terminated = std::abs(x - 0.8f) < 0.1f;
            s.reward = s.terminated ? 1.0 : -0.01;
            s.truncated = !s.terminated && t >= 40;
            obs[0] = x;
            return s;
        }
    };
};

// Goal-conditioned reach with a sparse reward, for hindsight relabelling: obs [x, goal], both in
// [-0.9, 0.9] at random; -1 per step until |x - goal| < 0.1 (then 0 and the episode ends); 20
// steps at most. The achieved goal is x.
class GoalReachTask : public learn::RlTask {
public:
    std::string envName() const override { return "goal-reach"; }
    int obsDim() const override { return 2; }
    learn::ActionSpace actionSpace() const override { return {learn::ActionSpace::Kind::Box, 1, {}}; }
    int maxEpisodeSteps() const override { return 20; }
    std::unique_ptr<learn::RlEnv> makeEnv() const override { return std::make_unique<Env>(*this); }
    bool goalConditioned() const override { return true; }
    learn::GoalLayout goalLayout() const override { return {1, 1}; }
    learn::RlEnv::Step relabel(std::span<float> next, bool /*envEnded*/) const override
    {
        return goalStep(next[0], next[1]);
    }
    static learn::RlEnv::Step goalStep(float x, float goal)
    {
        learn::RlEnv::Step s;
        s.terminated = std::abs(x - goal) < 0.1f;
        s.reward = s.terminated ? 0.0 : -1.0;
        return s;
    }

private:
    struct Env : learn::RlEnv {
        const GoalReachTask& task;
        float x = 0.0f, goal = 0.0f;
        int t = 0;
        explicit Env(const GoalReachTask& owner)
            : task(owner)
        {}
        void reset(std::mt19937_64& rng, std::span<float> obs) override
        {
            std::uniform_real_distribution<float> u(-0.9f, 0.9f);
            x = u(rng);
            goal = u(rng);
            t = 0;
            obs[0] = x;
            obs[1] = goal;
        }
        Step step(std::span<const float> a, std::mt19937_64&, std::span<float> obs) override
        {
            x = std::clamp(x + 0.25f * std::clamp(a[0], -1.0f, 1.0f), -1.0f, 1.0f);
            ++t;
            Step s = goalStep(x, goal);
            s.truncated = !s.terminated && t >= 20;
            obs[0] = x;
            obs[1] = goal;
            return s;
        }
        void achievedGoal(std::span<float> out) const override { out[0] = x; }
    };
};

} // namespace ltlens::testing
