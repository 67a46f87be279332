#include "env/ctf/ctf_environment.h"

#include "env/ctf/ctf_scene.h"
#include "experiment/experiment.h"
#include "util/errors.h"

#include <sstream>

namespace ltlens::env::ctf {

namespace {

// The messages of the experiment reader's own fields: capture-the-flag's settings were fields of
// "environment" before environments had settings.
std::string typeName(const nlohmann::json& v)
{
    if (v.is_number_integer())
        return "an integer";
    if (v.is_number())
        return "a number";
    if (v.is_string())
        return "a string";
    if (v.is_boolean())
        return "a boolean";
    if (v.is_array())
        return "an array";
    if (v.is_object())
        return "an object";
    return "null";
}

Rules readRules(const nlohmann::json& settings)
{
    Rules rules;
    if (const auto it = settings.find("max_steps"); it != settings.end()) {
        if (!it->is_number_integer())
            throw SettingsError("max_steps: expected an integer, got " + typeName(*it));
        const auto v = it->get<std::int64_t>();
        if (v < 1 || v > 1'000'000)
            throw SettingsError("max_steps: value " + std::to_string(v) +
                                " is outside [1, 1000000]");
        rules.maxSteps = static_cast<int>(v);
    }
    if (const auto it = settings.find("kill_probability"); it != settings.end()) {
        if (!it->is_number())
            throw SettingsError("kill_probability: expected a number, got " + typeName(*it));
        const double v = it->get<double>();
        if (!(v >= 0.0 && v <= 1.0)) {
            std::ostringstream text;
            text << "kill_probability: value " << v << " is outside [0, 1]";
            throw SettingsError(text.str());
        }
        rules.killProbability = v;
    }
    if (const auto it = settings.find("red_policy"); it != settings.end()) {
        if (!it->is_string())
            throw SettingsError("red_policy: expected a string, got " + typeName(*it));
        rules.redPolicy = it->get<std::string>();
        if (rules.redPolicy != "patrol" && rules.redPolicy != "capture" &&
            rules.redPolicy != "none")
            throw SettingsError("red_policy: unknown red policy '" + rules.redPolicy +
                                "' (known: patrol, capture, none)");
    }
    return rules;
}

std::shared_ptr<const Environment> create(const nlohmann::json& settings)
{
    requireKnownSettings(settings, {"map", "max_steps", "kill_probability", "red_policy"});
    const auto map = settings.find("map");
    if (map == settings.end())
        throw SettingsError("map: missing required field");
    if (!map->is_string())
        throw SettingsError("map: expected a string, got " + typeName(*map));
    return std::make_shared<const CtfEnvironment>(map->get<std::string>(), readRules(settings));
}

// One episode under the model's rules (CtfSimulator) behind the SDK's interface.
class CtfEpisode final : public Simulator {
public:
    explicit CtfEpisode(std::shared_ptr<const CtfModel> model)
        : m_model(std::move(model))
        , m_sim(*m_model)
    {}

    void reset(std::mt19937_64& rng) override
    {
        m_state = m_sim.reset(rng);
        m_time = 0;
    }
    StepResult step(std::span<const float> action, std::mt19937_64& rng) override
    {
        const int a = std::clamp(static_cast<int>(action[0]), 0, kActionCount - 1);
        const auto next = m_sim.step(m_state, a, rng);
        ++m_time;
        StepResult out;
        if (next.blueDead) {
            out.ended = out.failure = true;
            return out; // the state stays the last one blue was alive in
        }
        m_state = next.next;
        return out;
    }
    int time() const override { return m_time; }
    void observe(std::span<float> obs) const override { encodeObservation(*m_model, m_state, obs); }
    void features(std::span<double> values) const override
    {
        const int s = m_model->stateIndex(m_state);
        for (size_t k = 0; k < values.size(); ++k)
            values[k] = m_model->feature(s, static_cast<int>(k));
    }
    std::vector<double> saveState() const override
    {
        return {static_cast<double>(m_state.blue), static_cast<double>(m_state.red),
                m_state.redAlive ? 1.0 : 0.0, static_cast<double>(m_time)};
    }
    void loadState(std::span<const double> state) override
    {
        if (state.size() != 4)
            throw std::invalid_argument("capture-the-flag: a saved state has 4 numbers");
        m_state = {static_cast<int>(state[0]), static_cast<int>(state[1]), state[2] != 0.0};
        m_time = static_cast<int>(state[3]);
    }
    Scene scene() const override { return sceneOf(*m_model, m_state); }
    std::string caption() const override { return stateCaption(*m_model, m_state); }

private:
    std::shared_ptr<const CtfModel> m_model;
    CtfSimulator m_sim;
    State m_state;
    int m_time = 0;
};

} // namespace

CtfEnvironment::CtfEnvironment(std::filesystem::path map, Rules rules)
    : m_map(std::move(map))
    , m_rules(std::move(rules))
{}

nlohmann::json CtfEnvironment::settings() const
{
    return {{"map", m_map.string()},
            {"max_steps", m_rules.maxSteps},
            {"kill_probability", m_rules.killProbability},
            {"red_policy", m_rules.redPolicy}};
}

std::vector<Feature> CtfEnvironment::features() const
{
    // In featureNames() order (the model's feature columns).
    static const char* const descriptions[] = {
        "blue to red (100 once red is dead)",
        "blue to the red flag",
        "blue to the blue flag",
        "blue to the nearest blue-territory cell (0 inside)",
        "red to the blue flag (red's last cell once it is dead)",
        "red to the nearest red-territory cell (0 inside)",
    };
    std::vector<Feature> out;
    for (size_t k = 0; k < featureNames().size(); ++k)
        out.push_back({featureNames()[k], "cells", descriptions[k]});
    return out;
}

ActionSpace CtfEnvironment::actionSpace() const
{
    return {ActionSpace::Kind::Discrete, kActionCount, actionNames()};
}

std::unique_ptr<Simulator> CtfEnvironment::makeSimulator() const
{
    std::call_once(m_modelOnce, [this] {
        m_model = std::make_shared<const CtfModel>(Map::load(m_map), m_rules);
    });
    return std::make_unique<CtfEpisode>(m_model);
}

std::string CtfEnvironment::summary() const
{
    std::ostringstream out;
    out << "capture-the-flag, map " << m_map.filename().string() << ", " << m_rules.maxSteps
        << " steps, kill probability " << m_rules.killProbability << ", red policy "
        << m_rules.redPolicy;
    return out.str();
}

std::shared_ptr<const FiniteModel> finiteModelOf(std::shared_ptr<const CtfModel> model)
{
    auto out = std::make_shared<FiniteModel>();
    FiniteModel& m = *out;
    m.stateCount = model->stateCount();
    m.actionCount = kActionCount;
    m.actionNames = actionNames();
    m.rowStart.reserve(static_cast<size_t>(m.stateCount) * kActionCount + 1);
    m.rowStart.push_back(0);
    std::vector<std::pair<int, double>> successors;
    for (int s = 0; s < m.stateCount; ++s)
        for (int a = 0; a < kActionCount; ++a) {
            model->successors(s, a, successors);
            for (const auto& [next, p] : successors) {
                m.next.push_back(next == CtfModel::kBlueDead ? -1 : next);
                m.probability.push_back(p);
            }
            m.rowStart.push_back(static_cast<std::int64_t>(m.next.size()));
        }
    for (const auto& [s, p] : model->initialDistribution())
        m.initial.emplace_back(s, p);
    m.terminal.assign(static_cast<size_t>(m.stateCount), 0);
    m.horizon = model->rules().maxSteps;
    m.featureCount = static_cast<int>(featureNames().size());
    m.featureValues.resize(static_cast<size_t>(m.stateCount) * featureNames().size());
    for (int s = 0; s < m.stateCount; ++s)
        for (int k = 0; k < m.featureCount; ++k)
            m.featureValues[static_cast<size_t>(s) * featureNames().size() +
                            static_cast<size_t>(k)] = model->feature(s, k);
    m.caption = [model](int s) { return stateCaption(*model, model->state(s)); };
    m.scene = [model](int s) { return sceneOf(*model, model->state(s)); };
    m.observe = [model](int s, std::span<float> obs) {
        encodeObservation(*model, model->state(s), obs);
    };
    return out;
}

const EnvironmentType& ctfType()
{
    static const EnvironmentType type{
        "ctf", "capture-the-flag on a grid map, solved exactly (the paper's benchmark)", &create};
    return type;
}

const CtfEnvironment& ctfEnvironment(const EnvironmentConfig& config)
{
    const auto* env = dynamic_cast<const CtfEnvironment*>(config.simulator.get());
    if (!env)
        throw InputError("environment: capture-the-flag expected, not '" + config.name() + "'");
    return *env;
}

} // namespace ltlens::env::ctf
