#include "python_simulator.h"

#include "env/python/wire.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace ltlens::env::python {

namespace {

using nlohmann::json;

// Seeds below 2^53 survive the trip through saveState's doubles.
constexpr int kSeedShift = 11;

Shape::Kind shapeKind(const std::string& kind, const std::string& where)
{
    if (kind == "rect")
        return Shape::Kind::Rect;
    if (kind == "circle")
        return Shape::Kind::Circle;
    if (kind == "line")
        return Shape::Kind::Line;
    if (kind == "text")
        return Shape::Kind::Text;
    throw InputError(where + ": unknown shape kind '" + kind + "' (rect, circle, line, text)");
}

Scene parseScene(const std::string& text, const std::string& where)
{
    Scene scene;
    try {
        const json j = json::parse(text);
        scene.width = j.value("width", 0.0);
        scene.height = j.value("height", 0.0);
        scene.caption = j.value("caption", std::string());
        for (const auto& s : j.value("shapes", json::array())) {
            Shape shape;
            shape.kind = shapeKind(s.value("kind", std::string("rect")), where);
            shape.role = s.value("role", std::string());
            shape.x = s.value("x", 0.0);
            shape.y = s.value("y", 0.0);
            shape.w = s.value("w", 0.0);
            shape.h = s.value("h", 0.0);
            shape.heading = s.value("heading", 0.0);
            shape.label = s.value("label", std::string());
            scene.shapes.push_back(std::move(shape));
        }
    } catch (const json::exception& e) {
        throw InputError(where + ": returned a scene ltlens cannot read (" + e.what() + ")");
    }
    return scene;
}

} // namespace

PythonSimulator::PythonSimulator(std::shared_ptr<const Description> description,
                                 std::shared_ptr<HostProcess> host)
    : m_d(std::move(description))
    , m_host(std::move(host))
    , m_actionWidth(m_d->action.discrete() ? 1 : static_cast<size_t>(m_d->action.size))
    , m_obs(static_cast<size_t>(m_d->observationSize), 0.0f)
    , m_features(m_d->features.size(), 0.0)
{
    m_id = m_host->create();
}

PythonSimulator::~PythonSimulator()
{
    m_host->close(m_id);
}

void PythonSimulator::startEpisode(std::uint64_t seed)
{
    m_seed = seed;
    m_t = 0;
    m_actions.clear();
    m_host->reset(m_id, m_seed, m_obs, m_features);
}

void PythonSimulator::reset(std::mt19937_64& rng)
{
    startEpisode(rng() >> kSeedShift);
}

void PythonSimulator::advance(std::span<const float> action, StepReply* reply)
{
    const auto a = action.first(std::min(action.size(), m_actionWidth));
    const StepReply r = m_host->step(m_id, a, m_obs, m_features);
    m_actions.insert(m_actions.end(), a.begin(), a.end());
    ++m_t;
    if (reply)
        *reply = r;
}

StepResult PythonSimulator::step(std::span<const float> action, std::mt19937_64& /*rng*/)
{
    StepReply r;
    advance(action, &r);
    StepResult out;
    out.ended = (r.flags & (kTerminated | kTruncated)) != 0;
    out.success = (r.flags & kSuccess) != 0;
    out.failure = (r.flags & kFailure) != 0;
    out.reward = r.reward;
    return out;
}

void PythonSimulator::observe(std::span<float> obs) const
{
    std::copy_n(m_obs.begin(), std::min(obs.size(), m_obs.size()), obs.begin());
}

void PythonSimulator::features(std::span<double> values) const
{
    std::copy_n(m_features.begin(), std::min(values.size(), m_features.size()), values.begin());
}

std::vector<double> PythonSimulator::saveState() const
{
    std::vector<double> out;
    out.reserve(2 + m_actions.size());
    out.push_back(static_cast<double>(m_seed));
    out.push_back(m_t);
    out.insert(out.end(), m_actions.begin(), m_actions.end());
    return out;
}

void PythonSimulator::loadState(std::span<const double> state)
{
    if (state.size() < 2)
        throw InputError(m_d->name + ": a state has at least 2 numbers (seed, steps)");
    const auto steps = static_cast<size_t>(state[1]);
    if (state[1] < 0 || state.size() != 2 + steps * m_actionWidth)
        throw InputError(m_d->name + ": a state of " + std::to_string(state.size()) +
                         " numbers does not hold its " + std::to_string(steps) + " actions");
    startEpisode(static_cast<std::uint64_t>(state[0]));
    std::vector<float> action(m_actionWidth);
    for (size_t k = 0; k < steps; ++k) {
        for (size_t d = 0; d < m_actionWidth; ++d)
            action[d] = static_cast<float>(state[2 + k * m_actionWidth + d]);
        advance(action, nullptr);
    }
}

Scene PythonSimulator::scene() const
{
    Scene out;
    const auto [text, caption] = m_host->scene(m_id);
    if (!text.empty())
        out = parseScene(text, m_d->name + ".render_scene");
    if (out.caption.empty())
        out.caption = caption.empty() ? this->caption() : caption;
    return out;
}

std::string PythonSimulator::caption() const
{
    if (m_d->caption)
        if (std::string text = m_host->caption(m_id); !text.empty())
            return text;
    std::string out;
    char buf[64];
    for (size_t k = 0; k < m_d->features.size(); ++k) {
        std::snprintf(buf, sizeof buf, "%s %.3g", m_d->features[k].name.c_str(), m_features[k]);
        out += (k ? ", " : "") + std::string(buf);
    }
    return out;
}

} // namespace ltlens::env::python
