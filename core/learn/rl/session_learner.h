#pragma once

// The Learner of an RL algorithm whose trainings are sessions (PPO, SAC): one session per
// training, from the learner's settings. Private to core/learn/rl.

#include "learner.h"

#include <memory>
#include <string>
#include <utility>

namespace ltlens::learn {

template <class Config, class Session>
class SessionLearner final : public Learner {
public:
    SessionLearner(std::string name, Config config, double gamma)
        : m_name(std::move(name))
        , m_c(std::move(config))
        , m_gamma(gamma)
    {}
    std::string name() const override { return m_name; }
    std::unique_ptr<TrainingSession> start(const RlTask& task, std::uint64_t seed,
                                           std::stop_token stop) const override
    {
        return std::make_unique<Session>(m_c, m_gamma, task, seed, stop);
    }
    std::int64_t configuredSteps() const override { return m_c.steps; }

private:
    std::string m_name;
    Config m_c;
    double m_gamma;
};

} // namespace ltlens::learn
