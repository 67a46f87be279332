// A plugin whose simulator throws after a number of steps (setting "throw_after", counted over
// every simulator of the process): runs must name the plugin and the candidate, and keep what
// finished before. One feature, the position; a box action moves it.
#include <ltlens/plugin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

namespace {

using namespace ltlens::env;

std::atomic<long long> gSteps{0};

class FaultySimulator final : public Simulator {
public:
    explicit FaultySimulator(long long throwAfter)
        : m_throwAfter(throwAfter)
    {}
    void reset(std::mt19937_64& rng) override
    {
        m_x = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
        m_t = 0;
    }
    StepResult step(std::span<const float> action, std::mt19937_64& /*rng*/) override
    {
        if (++gSteps > m_throwAfter)
            throw std::runtime_error("the simulator broke at step " + std::to_string(gSteps.load()));
        m_x = std::clamp(m_x + 0.1 * std::clamp(double(action[0]), -1.0, 1.0), -2.0, 2.0);
        ++m_t;
        return {};
    }
    int time() const override { return m_t; }
    void observe(std::span<float> obs) const override { obs[0] = static_cast<float>(m_x); }
    void features(std::span<double> values) const override
    {
        values[0] = m_x;
        values[1] = std::abs(m_x);
    }
    std::vector<double> saveState() const override { return {m_x, double(m_t)}; }
    void loadState(std::span<const double> s) override
    {
        m_x = s[0];
        m_t = static_cast<int>(s[1]);
    }
    Scene scene() const override { return {}; }
    std::string caption() const override { return "x " + std::to_string(m_x); }

private:
    long long m_throwAfter;
    double m_x = 0.0;
    int m_t = 0;
};

class Faulty final : public Environment {
public:
    explicit Faulty(long long throwAfter)
        : m_throwAfter(throwAfter)
    {}
    nlohmann::json settings() const override { return {{"throw_after", m_throwAfter}}; }
    std::vector<Feature> features() const override
    {
        return {{"x", "m", "position"}, {"distance", "m", "distance from 0"}};
    }
    int observationSize() const override { return 1; }
    ActionSpace actionSpace() const override { return {ActionSpace::Kind::Box, 1, {"move"}}; }
    int maxSteps() const override { return 40; }
    std::unique_ptr<Simulator> makeSimulator() const override
    {
        return std::make_unique<FaultySimulator>(m_throwAfter);
    }

private:
    long long m_throwAfter;
};

std::shared_ptr<const Environment> create(const nlohmann::json& settings)
{
    requireKnownSettings(settings, {"throw_after"});
    return std::make_shared<const Faulty>(setting<long long>(settings, "throw_after", 1LL << 60));
}

const EnvironmentType kFaulty{"faulty", "throws after a number of steps", &create};

} // namespace

LTLENS_ENVIRONMENT_PLUGIN(kFaulty)
