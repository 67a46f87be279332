#include "python_environment.h"

#include "env/python/host_pool.h"
#include "env/python/python_simulator.h"
#include "util/errors.h"

namespace ltlens::env::python {

namespace {

using nlohmann::json;

Description readDescription(const std::string& text, const PythonConfig& config,
                            const std::string& label)
{
    const json d = json::parse(text);
    Description out;
    out.text = text;
    out.name = d.at("name").get<std::string>();
    out.summary = d.at("summary").get<std::string>();
    for (const auto& f : d.at("features"))
        out.features.push_back({f.at("name").get<std::string>(), f.at("unit").get<std::string>(),
                                f.at("description").get<std::string>()});
    out.observationSize = d.at("observation_size").get<int>();
    const json& action = d.at("action");
    out.action.kind =
        action.at("kind") == "discrete" ? ActionSpace::Kind::Discrete : ActionSpace::Kind::Box;
    out.action.size = action.at("size").get<int>();
    for (const auto& n : action.at("names"))
        out.action.names.push_back(n.is_string() ? n.get<std::string>() : n.dump());
    out.maxSteps = config.maxSteps;
    if (out.maxSteps == 0 && d.at("max_steps").is_number_integer())
        out.maxSteps = d.at("max_steps").get<int>();
    if (out.maxSteps < 1)
        throw InputError(label + " gives no time limit (spec.max_episode_steps or "
                                 "max_episode_steps): set \"max_steps\" in the experiment");
    out.scene = d.at("scene").get<bool>();
    out.caption = d.at("caption").get<bool>();
    for (const auto& s : d.at("sources"))
        out.sources.emplace_back(s.get<std::string>());
    return out;
}

class PythonEnvironment final : public Environment {
public:
    PythonEnvironment(const PythonConfig& config, std::shared_ptr<const Description> description,
                      std::shared_ptr<HostPool> hosts)
        : m_settings(config.settings)
        , m_description(std::move(description))
        , m_hosts(std::move(hosts))
    {}

    json settings() const override { return m_settings; }
    std::vector<Feature> features() const override { return m_description->features; }
    int observationSize() const override { return m_description->observationSize; }
    ActionSpace actionSpace() const override { return m_description->action; }
    int maxSteps() const override { return m_description->maxSteps; }
    std::unique_ptr<Simulator> makeSimulator() const override
    {
        return std::make_unique<PythonSimulator>(m_description, m_hosts->acquire());
    }
    std::string summary() const override { return m_description->summary; }
    std::string rewardName() const override { return "step-reward"; }

private:
    json m_settings;
    std::shared_ptr<const Description> m_description;
    std::shared_ptr<HostPool> m_hosts;
};

} // namespace

std::shared_ptr<const Environment> createPythonEnvironment(const PythonConfig& config,
                                                           PythonEnvironmentInfo& info)
{
    json path = json::array();
    for (const auto& p : config.pythonPath)
        path.push_back(p.string());
    const json request = {{"module", config.module},
                          {"class", config.className},
                          {"features", config.features},
                          {"python_path", path},
                          {"settings", config.settings}};
    const std::string label = config.module + "." + config.className;
    auto first = std::make_unique<HostProcess>(request.dump(), label);
    auto description =
        std::make_shared<const Description>(readDescription(first->description(), config, label));
    info.name = description->name;
    info.label = label;
    info.sources = description->sources;
    auto hosts = std::make_shared<HostPool>(request.dump(), label, std::move(first));
    return std::make_shared<const PythonEnvironment>(config, std::move(description),
                                                     std::move(hosts));
}

} // namespace ltlens::env::python
