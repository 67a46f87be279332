#include "env/finite_mdp/finite_mdp_environment.h"

#include "env/finite_mdp/finite_mdp_file.h"

#include <algorithm>
#include <map>
#include <cmath>
#include <sstream>

namespace ltlens::env::finite_mdp {

namespace {

using json = nlohmann::json;

// The views of a file's states: captions and drawings. They hold copies of what they show,
// because the model's view functions keep them alive and must not keep the model itself.
class FiniteMdpViews {
public:
    explicit FiniteMdpViews(const FiniteMdpData& data)
        : m_stateNames(data.stateNames)
        , m_gridRows(data.gridRows)
        , m_gridRoles(data.gridRoles)
        , m_position(data.position)
        , m_terminal(data.model->terminal)
    {}

    std::string caption(int s) const
    {
        if (!m_stateNames.empty())
            return m_stateNames[static_cast<size_t>(s)];
        std::ostringstream out;
        out << "state " << s;
        if (!m_position.empty() && !m_gridRows.empty())
            out << ", row " << y(s) << ", column " << x(s);
        else if (!m_position.empty())
            out << " at (" << x(s) << ", " << y(s) << ")";
        if (m_terminal[static_cast<size_t>(s)])
            out << ", terminal";
        return out.str();
    }

    Scene scene(int s) const
    {
        Scene scene;
        for (size_t r = 0; r < m_gridRows.size(); ++r) {
            const std::string& row = m_gridRows[r];
            scene.width = std::max(scene.width, static_cast<double>(row.size()));
            for (size_t c = 0; c < row.size(); ++c) {
                const auto it = m_gridRoles.find(row[c]);
                Shape cell;
                cell.role = it == m_gridRoles.end() ? "territory-none" : it->second;
                cell.x = static_cast<double>(c);
                cell.y = static_cast<double>(r);
                cell.w = cell.h = 1.0;
                scene.shapes.push_back(cell);
            }
        }
        scene.height = static_cast<double>(m_gridRows.size());
        if (!m_position.empty()) {
            Shape agent;
            agent.kind = Shape::Kind::Circle;
            agent.role = "agent-blue";
            agent.x = x(s) + 0.5;
            agent.y = y(s) + 0.5;
            agent.w = 0.35;
            scene.shapes.push_back(agent);
            scene.width = std::max(scene.width, agent.x + 0.5);
            scene.height = std::max(scene.height, agent.y + 0.5);
        }
        scene.caption = caption(s);
        return scene;
    }

private:
    double x(int s) const { return m_position[2 * static_cast<size_t>(s)]; }
    double y(int s) const { return m_position[2 * static_cast<size_t>(s) + 1]; }

    std::vector<std::string> m_stateNames;
    std::vector<std::string> m_gridRows;
    std::map<char, std::string> m_gridRoles;
    std::vector<double> m_position;
    std::vector<std::uint8_t> m_terminal;
};

// One episode: the state's index, sampled from the model's rows.
class FiniteMdpSimulator final : public Simulator {
public:
    FiniteMdpSimulator(std::shared_ptr<const FiniteModel> model,
                       std::shared_ptr<const FiniteMdpViews> views)
        : m_model(std::move(model))
        , m_views(std::move(views))
    {}

    void reset(std::mt19937_64& rng) override
    {
        const auto& initial = m_model->initial;
        m_state = sample(initial.size(), [&](size_t i) { return initial[i].second; },
                         [&](size_t i) { return initial[i].first; }, rng);
        m_time = 0;
    }
    StepResult step(std::span<const float> action, std::mt19937_64& rng) override
    {
        const FiniteModel& m = *m_model;
        StepResult result;
        ++m_time;
        if (m.terminal[static_cast<size_t>(m_state)]) {
            result.ended = true;
            return result;
        }
        const int a = std::clamp(static_cast<int>(action[0]), 0, m.actionCount - 1);
        const auto row = static_cast<size_t>(m_state) * static_cast<size_t>(m.actionCount) +
                         static_cast<size_t>(a);
        const auto begin = static_cast<size_t>(m.rowStart[row]);
        const auto count = static_cast<size_t>(m.rowStart[row + 1]) - begin;
        const int next = sample(count, [&](size_t i) { return m.probability[begin + i]; },
                                [&](size_t i) { return m.next[begin + i]; }, rng);
        // -1 ends the episode without a next state; the features stay those of the last one.
        result.ended = next < 0 || m.terminal[static_cast<size_t>(next)];
        if (next >= 0)
            m_state = next;
        return result;
    }
    int time() const override { return m_time; }
    void observe(std::span<float> obs) const override { obs[0] = static_cast<float>(m_state); }
    void features(std::span<double> values) const override
    {
        const FiniteModel& m = *m_model;
        for (int k = 0; k < m.featureCount; ++k)
            values[static_cast<size_t>(k)] = m.feature(m_state, k);
    }
    std::vector<double> saveState() const override
    {
        return {static_cast<double>(m_state), static_cast<double>(m_time)};
    }
    void loadState(std::span<const double> state) override
    {
        m_state = std::clamp(static_cast<int>(state[0]), 0, m_model->stateCount - 1);
        m_time = static_cast<int>(state[1]);
    }
    Scene scene() const override { return m_views->scene(m_state); }
    std::string caption() const override { return m_views->caption(m_state); }

private:
    template <class Probability, class Value>
    static int sample(size_t count, Probability probability, Value value, std::mt19937_64& rng)
    {
        double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
        for (size_t i = 0; i + 1 < count; ++i) {
            u -= probability(i);
            if (u < 0.0)
                return value(i);
        }
        return value(count - 1);
    }

    std::shared_ptr<const FiniteModel> m_model;
    std::shared_ptr<const FiniteMdpViews> m_views;
    int m_state = 0;
    int m_time = 0;
};

class FiniteMdpEnvironment final : public Environment {
public:
    FiniteMdpEnvironment(std::string file, FiniteMdpData data)
        : m_file(std::move(file))
        , m_features(std::move(data.features))
        , m_title(std::move(data.title))
        , m_description(std::move(data.description))
        , m_views(std::make_shared<const FiniteMdpViews>(data))
    {
        // The model shared with the exact path carries the views.
        auto model = std::move(data.model);
        model->caption = [views = m_views](int s) { return views->caption(s); };
        model->scene = [views = m_views](int s) { return views->scene(s); };
        model->observe = [](int s, std::span<float> obs) { obs[0] = static_cast<float>(s); };
        m_model = std::move(model);
    }

    json settings() const override { return {{"file", m_file}}; }
    std::vector<Feature> features() const override { return m_features; }
    int observationSize() const override { return 1; }
    ActionSpace actionSpace() const override
    {
        return {ActionSpace::Kind::Discrete, m_model->actionCount, m_model->actionNames};
    }
    int maxSteps() const override { return m_model->horizon; }
    std::unique_ptr<Simulator> makeSimulator() const override
    {
        return std::make_unique<FiniteMdpSimulator>(m_model, m_views);
    }
    std::string summary() const override
    {
        std::ostringstream out;
        if (!m_title.empty())
            out << m_title << ". ";
        if (!m_description.empty())
            out << m_description << " ";
        std::int64_t transitions = static_cast<std::int64_t>(m_model->next.size());
        out << m_model->stateCount << " states, " << m_model->actionCount << " actions, "
            << transitions << " transitions, at most " << m_model->horizon
            << " steps per episode";
        return out.str();
    }
    std::shared_ptr<const FiniteModel> finiteModel() const override { return m_model; }

private:
    std::string m_file;
    std::vector<Feature> m_features;
    std::string m_title, m_description;
    std::shared_ptr<const FiniteMdpViews> m_views;
    std::shared_ptr<const FiniteModel> m_model;
};

std::shared_ptr<const Environment> create(const json& settings)
{
    requireKnownSettings(settings, {"file"});
    const auto it = settings.find("file");
    if (it == settings.end() || !it->is_string() || it->get<std::string>().empty())
        throw SettingsError("file: required: the finite-MDP file (docs/finite-mdp-format.md)");
    const std::string file = it->get<std::string>();
    return std::make_shared<const FiniteMdpEnvironment>(file, readFiniteMdpFile(file));
}

} // namespace

const EnvironmentType& finiteMdpType()
{
    static const EnvironmentType type{
        "finite-mdp", "a finite MDP read from a file (states, actions, transitions, features)",
        &create};
    return type;
}

} // namespace ltlens::env::finite_mdp
