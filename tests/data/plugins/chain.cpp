// A finite environment as a plugin: a slippery corridor of `cells` cells with a pit and a goal
// at the right end. It gives its finite model, so ltlens explains its policies exactly.
#include <ltlens/environment.h>
#include <ltlens/plugin.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace {

using namespace ltlens::env;

struct Chain {
    int cells = 8;
    int pit = 2;
    double slip = 0.1; // the move goes the other way
    int start = 4;
};

// The successors of (cell, action) as (next, probability); the terminal cells have none.
// Actions: 0 left, 1 stay, 2 right.
std::vector<std::pair<int, double>> successors(const Chain& c, int cell, int action)
{
    if (cell == c.pit || cell == c.cells - 1)
        return {};
    const auto clamp = [&](int x) { return std::clamp(x, 0, c.cells - 1); };
    if (action == 1)
        return {{cell, 1.0}};
    const int dir = action == 0 ? -1 : 1;
    return {{clamp(cell + dir), 1.0 - c.slip}, {clamp(cell - dir), c.slip}};
}

void featuresOf(const Chain& c, int cell, std::span<double> out)
{
    out[0] = static_cast<double>(c.cells - 1 - cell);
    out[1] = std::abs(static_cast<double>(cell - c.pit));
}

class ChainSimulator final : public Simulator {
public:
    explicit ChainSimulator(Chain c)
        : m_c(c)
    {}
    void reset(std::mt19937_64&) override
    {
        m_cell = m_c.start;
        m_t = 0;
    }
    StepResult step(std::span<const float> action, std::mt19937_64& rng) override
    {
        const auto next = successors(m_c, m_cell, static_cast<int>(action[0]));
        double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
        for (const auto& [cell, p] : next) {
            m_cell = cell;
            if ((u -= p) < 0.0)
                break;
        }
        ++m_t;
        StepResult r;
        r.ended = m_cell == m_c.pit || m_cell == m_c.cells - 1;
        r.failure = m_cell == m_c.pit;
        r.success = m_cell == m_c.cells - 1;
        return r;
    }
    int time() const override { return m_t; }
    void observe(std::span<float> obs) const override
    {
        obs[0] = static_cast<float>(m_cell) / static_cast<float>(m_c.cells - 1);
    }
    void features(std::span<double> values) const override { featuresOf(m_c, m_cell, values); }
    std::vector<double> saveState() const override { return {double(m_cell), double(m_t)}; }
    void loadState(std::span<const double> s) override
    {
        m_cell = static_cast<int>(s[0]);
        m_t = static_cast<int>(s[1]);
    }
    Scene scene() const override { return {}; }
    std::string caption() const override { return "cell " + std::to_string(m_cell); }

private:
    Chain m_c;
    int m_cell = 0;
    int m_t = 0;
};

class ChainEnvironment final : public Environment {
public:
    explicit ChainEnvironment(Chain c)
        : m_c(c)
    {}
    nlohmann::json settings() const override
    {
        return {{"cells", m_c.cells}, {"slip", m_c.slip}};
    }
    std::vector<Feature> features() const override
    {
        return {{"d_goal", "cells", "cells to the goal"}, {"d_pit", "cells", "cells to the pit"}};
    }
    int observationSize() const override { return 1; }
    ActionSpace actionSpace() const override
    {
        return {ActionSpace::Kind::Discrete, 3, {"left", "stay", "right"}};
    }
    int maxSteps() const override { return 30; }
    std::unique_ptr<Simulator> makeSimulator() const override
    {
        return std::make_unique<ChainSimulator>(m_c);
    }
    std::shared_ptr<const FiniteModel> finiteModel() const override
    {
        auto m = std::make_shared<FiniteModel>();
        m->stateCount = m_c.cells;
        m->actionCount = 3;
        m->actionNames = {"left", "stay", "right"};
        m->rowStart.push_back(0);
        for (int s = 0; s < m_c.cells; ++s)
            for (int a = 0; a < 3; ++a) {
                for (const auto& [next, p] : successors(m_c, s, a)) {
                    m->next.push_back(next);
                    m->probability.push_back(p);
                }
                m->rowStart.push_back(static_cast<std::int64_t>(m->next.size()));
            }
        m->initial = {{m_c.start, 1.0}};
        for (int s = 0; s < m_c.cells; ++s)
            m->terminal.push_back(s == m_c.pit || s == m_c.cells - 1 ? 1 : 0);
        m->horizon = maxSteps();
        m->featureCount = 2;
        m->featureValues.resize(static_cast<size_t>(2 * m_c.cells));
        for (int s = 0; s < m_c.cells; ++s)
            featuresOf(m_c, s, std::span<double>(&m->featureValues[static_cast<size_t>(2 * s)], 2));
        m->caption = [](int s) { return "cell " + std::to_string(s); };
        const int cells = m_c.cells;
        m->observe = [cells](int s, std::span<float> obs) {
            obs[0] = static_cast<float>(s) / static_cast<float>(cells - 1);
        };
        return m;
    }

private:
    Chain m_c;
};

std::shared_ptr<const Environment> create(const nlohmann::json& settings)
{
    requireKnownSettings(settings, {"cells", "slip"});
    Chain c;
    c.cells = setting(settings, "cells", c.cells);
    c.slip = setting(settings, "slip", c.slip);
    if (c.cells < 6)
        throw SettingsError("cells: at least 6");
    return std::make_shared<const ChainEnvironment>(c);
}

const EnvironmentType kChain{"chain", "a slippery corridor with a pit and a goal", &create};

} // namespace

LTLENS_ENVIRONMENT_PLUGIN(kChain)
