#include "ctf_task.h"

namespace ltlens::learn {

namespace {

class CtfEnv : public RlEnv {
public:
    explicit CtfEnv(const CtfTask& task)
        : m_task(task)
        , m_model(task.product().model())
        , m_sim(m_model)
    {}

    void reset(std::mt19937_64& rng, std::span<float> obs) override
    {
        m_state = m_sim.reset(rng);
        m_t = 0;
        env::ctf::encodeObservation(m_model, m_state, obs);
    }

    Step step(std::span<const float> action, std::mt19937_64& rng, std::span<float> obs) override
    {
        const int a = static_cast<int>(action[0]);
        const auto next = m_sim.step(m_state, a, rng);
        Step out;
        ++m_t;
        m_state = next.next;
        if (next.blueDead) {
            out.terminated = true;
        } else {
            const int s = m_model.stateIndex(m_state);
            out.reward = m_task.labels().reward(s);
            out.terminated = m_task.labels().arrival[static_cast<size_t>(s)] != Arrival::Continue;
        }
        out.truncated = !out.terminated && m_t >= m_model.rules().maxSteps;
        env::ctf::encodeObservation(m_model, m_state, obs);
        return out;
    }

private:
    const CtfTask& m_task;
    const env::ctf::CtfModel& m_model;
    env::ctf::CtfSimulator m_sim;
    env::ctf::State m_state{};
    int m_t = 0;
};

} // namespace

CtfTask::CtfTask(std::shared_ptr<const CtfProduct> product, ArrivalLabels labels)
    : m_product(std::move(product))
    , m_labels(std::move(labels))
{}

int CtfTask::obsDim() const
{
    return env::ctf::kObservationSize;
}

ActionSpace CtfTask::actionSpace() const
{
    return {ActionSpace::Kind::Discrete, env::ctf::kActionCount};
}

int CtfTask::maxEpisodeSteps() const
{
    return m_product->model().rules().maxSteps;
}

std::unique_ptr<RlEnv> CtfTask::makeEnv() const
{
    return std::make_unique<CtfEnv>(*this);
}

} // namespace ltlens::learn
