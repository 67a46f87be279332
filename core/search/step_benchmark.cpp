#include "step_benchmark.h"

#include "util/errors.h"

#include <chrono>
#include <vector>

namespace ltlens::search {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Uniform random actions of a space: an index, or a point of [-1, 1]^size.
class RandomActions {
public:
    explicit RandomActions(const env::ActionSpace& space)
        : m_discrete(space.discrete())
        , m_index(0, std::max(0, space.size - 1))
        , m_action(space.discrete() ? 1 : static_cast<size_t>(space.size))
    {}
    std::span<const float> draw(std::mt19937_64& rng)
    {
        if (m_discrete) {
            m_action[0] = static_cast<float>(m_index(rng));
        } else {
            for (float& a : m_action)
                a = m_box(rng);
        }
        return m_action;
    }

private:
    bool m_discrete;
    std::uniform_int_distribution<int> m_index;
    std::uniform_real_distribution<float> m_box{-1.0f, 1.0f};
    std::vector<float> m_action;
};

void checkStop(long long k, const std::stop_token& stop)
{
    if ((k & 0xffff) == 0 && stop.stop_requested())
        throw Cancelled();
}

} // namespace

StepTiming timeSimulator(const env::Environment& environment, long long steps,
                         std::mt19937_64& rng, std::stop_token stop)
{
    RandomActions actions(environment.actionSpace());
    auto sim = environment.makeSimulator();
    const int limit = environment.maxSteps();
    StepTiming out;
    out.steps = steps;
    sim->reset(rng);
    const auto start = Clock::now();
    for (long long k = 0; k < steps; ++k) {
        const auto r = sim->step(actions.draw(rng), rng);
        if (r.ended || sim->time() >= limit) {
            sim->reset(rng);
            ++out.episodes;
        }
        checkStop(k, stop);
    }
    out.seconds = secondsSince(start);
    return out;
}

StepTiming timeProduct(const learn::ProductTask& task, long long steps, std::mt19937_64& rng,
                       std::stop_token stop)
{
    RandomActions actions(task.actionSpace());
    auto env = task.makeEnv();
    std::vector<float> obs(static_cast<size_t>(task.obsDim()));
    StepTiming out;
    out.steps = steps;
    env->reset(rng, obs);
    const auto start = Clock::now();
    for (long long k = 0; k < steps; ++k) {
        const auto r = env->step(actions.draw(rng), rng, obs);
        if (r.terminated || r.truncated) {
            env->reset(rng, obs);
            ++out.episodes;
        }
        checkStop(k, stop);
    }
    out.seconds = secondsSince(start);
    return out;
}

} // namespace ltlens::search
