#include "env/ctf/ctf_task.h"

#include <algorithm>
#include <sstream>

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
    return {ActionSpace::Kind::Discrete, env::ctf::kActionCount, env::ctf::actionNames()};
}

int CtfTask::maxEpisodeSteps() const
{
    return m_product->model().rules().maxSteps;
}

std::unique_ptr<RlEnv> CtfTask::makeEnv() const
{
    return std::make_unique<CtfEnv>(*this);
}

// The observation holds coordinates scaled to [0, 1] (env::ctf::encodeObservation); a small MLP
// fed those must learn walls, territories and "red is next to blue" as smooth functions of four
// numbers, and PPO plateaus below the optimum on the paper's map. One-hot cells let it learn
// per-cell behaviour; the offset makes adjacency to red a simple function of the input.
std::optional<InputFeatures> CtfTask::inputFeatures(const std::string& name) const
{
    if (name != "cells")
        return std::nullopt;
    const auto& map = m_product->model().map();
    const int rows = map.rows(), cols = map.cols();
    const int rowScale = std::max(rows - 1, 1), colScale = std::max(cols - 1, 1);
    const int cells = rows * cols;
    std::ostringstream b;
    // Observation column -> integer row or column, as encodeObservation scaled it.
    const auto index = [&](const char* variable, int column, int scale, int count) {
        b << "    " << variable << " = torch.clamp(torch.round(obs[:, " << column << "] * " << scale
          << ".0), 0, " << count - 1 << ").long()\n";
    };
    index("br", 0, rowScale, rows);
    index("bc", 1, colScale, cols);
    index("rr", 2, rowScale, rows);
    index("rc", 3, colScale, cols);
    b << "    all_cells = torch.arange(" << cells << ").unsqueeze(0)\n"
      << "    blue = ((br * " << cols << " + bc).unsqueeze(1) == all_cells).float()\n"
      << "    red = ((rr * " << cols << " + rc).unsqueeze(1) == all_cells).float()\n"
      << "    dr = (rr - br).float() / " << rowScale << ".0\n"
      << "    dc = (rc - bc).float() / " << colScale << ".0\n"
      << "    steps = ((rr - br).abs() + (rc - bc).abs()).float() / " << rowScale + colScale
      << ".0\n"
      << "    offset = torch.stack([dr, dc, dr.abs(), dc.abs(), steps], 1)\n"
      << "    return torch.cat([blue, red, obs[:, 4:5], offset], 1)\n";
    return InputFeatures{"cells", 2 * cells + 1 + 5, b.str(), rows, cols};
}

} // namespace ltlens::learn
