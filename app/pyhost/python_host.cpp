#include "python_host.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

namespace ltlens::pyhost {

namespace wire = env::python;

namespace {

std::string firstLine(const std::string& s)
{
    const auto end = s.find('\n');
    return end == std::string::npos ? s : s.substr(0, end);
}

std::string exceptionLine(py::error_already_set& e)
{
    std::string type = "Exception";
    std::string message;
    try {
        type = py::str(e.type().attr("__name__"));
        message = py::str(e.value());
    } catch (...) {
        // Even the exception cannot be printed; its type is better than nothing.
    }
    message = firstLine(message);
    return message.empty() ? type : type + ": " + message;
}

std::string tracebackOf(py::error_already_set& e)
{
    try {
        const py::list lines = py::module_::import("traceback")
                                   .attr("format_exception")(e.type(), e.value(), e.trace());
        std::string out;
        for (const auto& line : lines)
            out += py::str(line).cast<std::string>();
        return out;
    } catch (...) {
        return e.what();
    }
}

// `module.name`, imported; a failure names the module and what was missing.
py::object member(const std::string& module, const std::string& name, const char* what)
{
    py::module_ m;
    try {
        m = py::module_::import(module.c_str());
    } catch (py::error_already_set& e) {
        throw Failure{"cannot import module '" + module + "': " + exceptionLine(e), tracebackOf(e)};
    }
    if (!py::hasattr(m, name.c_str()))
        throw Failure{"module '" + module + "' has no " + what + " '" + name + "'", {}};
    return m.attr(name.c_str());
}

std::string typeName(py::handle h)
{
    return py::str(py::type::handle_of(h).attr("__name__"));
}

// Gymnasium returns tuples; a list is an observation, not (obs, info).
bool isTuple(py::handle h, size_t& size)
{
    if (!py::isinstance<py::tuple>(h))
        return false;
    size = py::len(h);
    return true;
}

} // namespace

void PythonHost::fail(const std::string& method, const std::string& what) const
{
    throw Failure{(method.empty() ? m_label : m_label + "." + method) + ": " + what, {}};
}

void PythonHost::failPython(const std::string& method, py::error_already_set& e) const
{
    const std::string where =
        method.find('.') != std::string::npos || m_label.empty() ? method : m_label + "." + method;
    throw Failure{where + " raised " + exceptionLine(e), tracebackOf(e)};
}

std::string PythonHost::handle(const std::string& request)
{
    wire::Writer out;
    try {
        wire::Reader in(request);
        const auto op = static_cast<wire::Op>(in.u8());
        wire::Writer body;
        switch (op) {
        case wire::Op::Describe:
            body.text(describe(in.text()));
            break;
        case wire::Op::Create:
            body.u32(create());
            break;
        case wire::Op::Reset:
            reset(in, body);
            break;
        case wire::Op::Step:
            step(in, body);
            break;
        case wire::Op::Scene:
            scene(in, body);
            break;
        case wire::Op::Caption:
            body.text(caption(instance(in.u32())));
            break;
        case wire::Op::Close:
            m_instances.erase(in.u32());
            break;
        default:
            throw Failure{"ltlens-pyhost: unknown request " + std::to_string(int(op)), {}};
        }
        out.u8(static_cast<std::uint8_t>(wire::Status::Ok));
        return out.bytes() + body.bytes();
    } catch (const Failure& f) {
        out.clear();
        out.u8(static_cast<std::uint8_t>(wire::Status::Error)).text(f.line).text(f.traceback);
    } catch (py::error_already_set& e) {
        out.clear();
        out.u8(static_cast<std::uint8_t>(wire::Status::Error))
            .text((m_label.empty() ? std::string("python") : m_label) + ": " + exceptionLine(e))
            .text(tracebackOf(e));
    } catch (const std::exception& e) {
        out.clear();
        out.u8(static_cast<std::uint8_t>(wire::Status::Error)).text(e.what()).text("");
    }
    return out.bytes();
}

void PythonHost::configure(const std::string& configJson)
{
    const py::dict config = py::module_::import("json").attr("loads")(configJson);
    const std::string moduleName = config["module"].cast<std::string>();
    const std::string className = config["class"].cast<std::string>();
    m_label = moduleName + "." + className;
    py::list sysPath = py::module_::import("sys").attr("path");
    // The experiment's folders come first, so that its module wins over an installed namesake.
    const py::list extra = config["python_path"];
    for (size_t k = extra.size(); k-- > 0;)
        sysPath.insert(0, extra[k]);
    m_class = member(moduleName, className, "class");
    for (const char* method : {"reset", "step"})
        if (!py::hasattr(m_class, method))
            fail("", std::string("no method ") + method +
                         " (the class follows Gymnasium's API: reset(seed=...) -> (obs, info), "
                         "step(action) -> (obs, reward, terminated, truncated, info))");
    const std::string features = config["features"].cast<std::string>();
    if (features.empty()) {
        if (!py::hasattr(m_class, "features"))
            fail("", "no method features(obs) -> dict[str, float], and the experiment names no "
                     "features function (\"features\": \"module:function\")");
        m_featuresLabel = m_label + ".features";
    } else {
        const auto colon = features.find(':');
        const std::string fnModule = features.substr(0, colon);
        const std::string fnName = colon == std::string::npos ? "" : features.substr(colon + 1);
        if (fnName.empty())
            throw Failure{"features: expected \"module:function\", got \"" + features + "\"", {}};
        m_featuresFunction = member(fnModule, fnName, "function");
        m_featuresLabel = fnModule + "." + fnName;
    }
    m_settings = config["settings"];
}

py::object PythonHost::construct(const std::string& doing)
{
    try {
        return m_class(**m_settings);
    } catch (py::error_already_set& e) {
        throw Failure{m_label + "(**settings) raised " + exceptionLine(e) + doing, tracebackOf(e)};
    }
}

std::string PythonHost::describe(const std::string& configJson)
{
    configure(configJson);
    py::object probe = construct("");
    const py::dict d = describeEnvironment(probe);
    m_configured = true;
    return py::module_::import("json").attr("dumps")(d).cast<std::string>();
}

// Reads the action space by duck typing (Gymnasium's Discrete has n, Box has shape, low, high),
// then one reset with seed 0 for the observation's size and the features' names.
py::dict PythonHost::describeEnvironment(py::object probe)
{
    if (!py::hasattr(probe, "action_space"))
        fail("", "no attribute action_space (Gymnasium's Discrete(n) or Box(low, high, shape))");
    const py::object space = probe.attr("action_space");
    py::dict action;
    py::list names;
    if (py::hasattr(space, "n")) {
        m_discrete = true;
        m_actionSize = space.attr("n").cast<int>();
        if (m_actionSize < 1)
            fail("", "action_space.n must be at least 1");
        action["kind"] = "discrete";
    } else if (py::hasattr(space, "shape")) {
        m_discrete = false;
        m_actionShape = space.attr("shape").cast<std::vector<py::ssize_t>>();
        m_actionSize = 1;
        for (auto n : m_actionShape)
            m_actionSize *= static_cast<int>(n);
        if (m_actionSize < 1)
            fail("", "action_space.shape must hold at least one number");
        if (py::hasattr(space, "low") && py::hasattr(space, "high")) {
            using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
            const auto low = Array::ensure(space.attr("low"));
            const auto high = Array::ensure(space.attr("high"));
            bool finite = low && high && low.size() == m_actionSize && high.size() == m_actionSize;
            for (py::ssize_t k = 0; finite && k < m_actionSize; ++k)
                finite = std::isfinite(low.data()[k]) && std::isfinite(high.data()[k]);
            if (finite)
                for (py::ssize_t k = 0; k < m_actionSize; ++k) {
                    m_low.push_back(low.data()[k]);
                    m_high.push_back(high.data()[k]);
                }
        }
        action["kind"] = "box";
    } else {
        fail("", "action_space has neither n (discrete) nor shape (box)");
    }
    action["size"] = m_actionSize;
    if (py::hasattr(probe, "action_names"))
        names = py::list(probe.attr("action_names"));
    action["names"] = names;

    wire::Writer scratch;
    const py::object obs = resetObservation(probe, 0);
    writeObservation(obs, "reset", scratch);
    // The first answer of the features fixes their names and order.
    const py::object values = featureValues(probe, obs);
    if (!py::isinstance<py::dict>(values))
        throw Failure{m_featuresLabel + ": returned " + typeName(values) +
                          ", expected a dict of feature names to numbers",
                      {}};
    const py::dict units = py::hasattr(m_class, "feature_units")
                               ? py::dict(m_class.attr("feature_units"))
                               : py::dict();
    const py::dict descriptions = py::hasattr(m_class, "feature_descriptions")
                                      ? py::dict(m_class.attr("feature_descriptions"))
                                      : py::dict();
    py::list features;
    for (const auto& item : py::reinterpret_borrow<py::dict>(values)) {
        const std::string name = py::str(item.first);
        m_featureNames.push_back(name);
        py::dict f;
        f["name"] = name;
        f["unit"] = units.contains(name) ? py::str(units[name.c_str()]) : py::str("");
        f["description"] =
            descriptions.contains(name) ? py::str(descriptions[name.c_str()]) : py::str("");
        features.append(f);
    }
    if (m_featureNames.empty())
        throw Failure{m_featuresLabel + ": returned no features", {}};
    writeFeatures(values, scratch);

    py::dict d;
    d["name"] = py::hasattr(m_class, "ltlens_name") ? py::str(m_class.attr("ltlens_name"))
                                                    : py::str(m_label);
    std::string summary;
    if (py::hasattr(m_class, "__doc__") && !m_class.attr("__doc__").is_none())
        summary = firstLine(py::str(m_class.attr("__doc__")).cast<std::string>());
    d["summary"] = summary;
    d["features"] = features;
    d["observation_size"] = m_observationSize;
    d["action"] = action;
    py::object limit = py::none();
    if (py::hasattr(probe, "spec") && !probe.attr("spec").is_none() &&
        py::hasattr(probe.attr("spec"), "max_episode_steps"))
        limit = probe.attr("spec").attr("max_episode_steps");
    else if (py::hasattr(probe, "max_episode_steps"))
        limit = probe.attr("max_episode_steps");
    d["max_steps"] = limit;
    py::list sources;
    const py::module_ inspect = py::module_::import("inspect");
    for (py::object code : {m_class, m_featuresFunction}) {
        if (!code)
            continue;
        try {
            const py::object file = inspect.attr("getsourcefile")(code);
            if (!file.is_none())
                sources.append(py::module_::import("os.path").attr("abspath")(file));
        } catch (py::error_already_set&) {
            // A class defined in C has no source file; it is keyed by its name only.
        }
    }
    d["sources"] = sources;
    d["scene"] = py::hasattr(m_class, "render_scene");
    d["caption"] = py::hasattr(m_class, "caption");
    if (py::hasattr(probe, "close"))
        probe.attr("close")();
    return d;
}

std::uint32_t PythonHost::create()
{
    if (!m_configured)
        throw Failure{"ltlens-pyhost: create before describe", {}};
    const std::uint32_t id = m_next++;
    m_instances[id] = Instance{construct(""), py::none()};
    return id;
}

PythonHost::Instance& PythonHost::instance(std::uint32_t id)
{
    const auto it = m_instances.find(id);
    if (it == m_instances.end())
        throw Failure{"ltlens-pyhost: no instance " + std::to_string(id), {}};
    return it->second;
}

void PythonHost::writeObservation(py::handle obs, const char* method, wire::Writer& out)
{
    using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
    const auto a = Array::ensure(obs);
    if (!a)
        fail(method, "returned an observation of type " + typeName(obs) +
                         ", expected a NumPy array or a list of numbers");
    const auto n = static_cast<size_t>(a.size());
    if (m_observationSize == 0) {
        if (n == 0)
            fail(method, "returned an empty observation");
        m_observationSize = n;
    } else if (n != m_observationSize) {
        std::ostringstream shape;
        for (py::ssize_t k = 0; k < a.ndim(); ++k)
            shape << (k ? ", " : "") << a.shape(k);
        fail(method, "returned an observation of shape (" + shape.str() + "), " +
                         std::to_string(n) + " numbers instead of " +
                         std::to_string(m_observationSize));
    }
    std::vector<float> values(n);
    for (size_t k = 0; k < n; ++k) {
        const double v = a.data()[k];
        if (!std::isfinite(v))
            fail(method, "returned an observation with " +
                             std::string(std::isnan(v) ? "NaN" : "an infinity") + " at index " +
                             std::to_string(k));
        values[k] = static_cast<float>(v);
    }
    out.floats(values);
}

py::object PythonHost::featureValues(py::handle env, py::handle obs)
{
    try {
        return m_featuresFunction ? m_featuresFunction(obs) : env.attr("features")(obs);
    } catch (py::error_already_set& e) {
        failPython(m_featuresLabel, e);
    }
}

void PythonHost::writeFeatures(py::handle values, wire::Writer& out)
{
    if (!py::isinstance<py::dict>(values))
        throw Failure{m_featuresLabel + ": returned " + typeName(values) +
                          ", expected a dict of feature names to numbers",
                      {}};
    const auto dict = py::reinterpret_borrow<py::dict>(values);
    std::vector<double> numbers(m_featureNames.size());
    for (size_t k = 0; k < numbers.size(); ++k) {
        const std::string& name = m_featureNames[k];
        if (!dict.contains(name))
            throw Failure{m_featuresLabel + ": returned no '" + name +
                              "' (the first call gave it; every call must give the same names)",
                          {}};
        double v = 0.0;
        try {
            v = py::float_(dict[name.c_str()]).cast<double>();
        } catch (py::error_already_set& e) {
            throw Failure{m_featuresLabel + ": '" + name + "' is not a number (" +
                              exceptionLine(e) + ")",
                          tracebackOf(e)};
        }
        if (std::isnan(v))
            throw Failure{m_featuresLabel + ": '" + name + "' is NaN", {}};
        numbers[k] = v;
    }
    out.doubles(numbers);
}

py::object PythonHost::resetObservation(py::handle env, std::uint64_t seed)
{
    py::object result;
    try {
        result = env.attr("reset")(py::arg("seed") = seed);
    } catch (py::error_already_set& e) {
        failPython("reset", e);
    }
    size_t arity = 0;
    if (!isTuple(result, arity) || arity != 2)
        fail("reset", "returned " + (arity ? std::to_string(arity) + " values" : typeName(result)) +
                          ", Gymnasium's API has 2: (obs, info)");
    return py::reinterpret_borrow<py::sequence>(result)[0];
}

void PythonHost::reset(wire::Reader& in, wire::Writer& out)
{
    Instance& inst = instance(in.u32());
    inst.observation = resetObservation(inst.env, in.u64());
    writeObservation(inst.observation, "reset", out);
    writeFeatures(featureValues(inst.env, inst.observation), out);
}

py::object PythonHost::actionObject(const std::vector<float>& action)
{
    if (m_discrete) {
        const int index = action.empty() ? 0 : static_cast<int>(action[0]);
        return py::int_(index);
    }
    if (static_cast<int>(action.size()) != m_actionSize)
        throw Failure{"ltlens-pyhost: an action of " + std::to_string(action.size()) +
                          " numbers for a box of " + std::to_string(m_actionSize),
                      {}};
    py::array_t<float> a(static_cast<py::ssize_t>(action.size()));
    float* p = a.mutable_data();
    for (size_t k = 0; k < action.size(); ++k) {
        const double u = std::clamp(static_cast<double>(action[k]), -1.0, 1.0);
        p[k] = static_cast<float>(
            m_low.empty() ? u : m_low[k] + 0.5 * (u + 1.0) * (m_high[k] - m_low[k]));
    }
    return a.reshape(m_actionShape);
}

namespace {

bool infoFlag(const py::dict& info, std::initializer_list<const char*> keys)
{
    for (const char* key : keys)
        if (info.contains(key))
            return py::bool_(info[key]).cast<bool>();
    return false;
}

} // namespace

void PythonHost::step(wire::Reader& in, wire::Writer& out)
{
    Instance& inst = instance(in.u32());
    std::vector<float> action;
    in.floats(action);
    const py::object a = actionObject(action);
    py::object result;
    try {
        result = inst.env.attr("step")(a);
    } catch (py::error_already_set& e) {
        failPython("step", e);
    }
    size_t arity = 0;
    if (!isTuple(result, arity) || arity != 5)
        fail("step", "returned " + (arity ? std::to_string(arity) + " values" : typeName(result)) +
                         ", Gymnasium's API has 5: (obs, reward, terminated, truncated, info)");
    const auto r = py::reinterpret_borrow<py::sequence>(result);
    double reward = 0.0;
    std::uint8_t flags = 0;
    try {
        reward = py::float_(r[1]).cast<double>();
        if (py::bool_(r[2]).cast<bool>())
            flags |= wire::kTerminated;
        if (py::bool_(r[3]).cast<bool>())
            flags |= wire::kTruncated;
        if (py::isinstance<py::dict>(r[4])) {
            const auto info = py::reinterpret_borrow<py::dict>(r[4]);
            if (infoFlag(info, {"is_success", "success"}))
                flags |= wire::kSuccess;
            if (infoFlag(info, {"failure", "crashed"}))
                flags |= wire::kFailure;
        }
    } catch (py::error_already_set& e) {
        fail("step", "returned a reward, terminated or truncated that is not a number (" +
                         exceptionLine(e) + ")");
    }
    if (!std::isfinite(reward))
        fail("step", "returned a reward that is not finite");
    inst.observation = r[0];
    out.u8(flags).f64(reward);
    writeObservation(inst.observation, "step", out);
    writeFeatures(featureValues(inst.env, inst.observation), out);
}

void PythonHost::scene(wire::Reader& in, wire::Writer& out)
{
    Instance& inst = instance(in.u32());
    std::string scene;
    if (py::hasattr(inst.env, "render_scene")) {
        try {
            const py::object s = inst.env.attr("render_scene")(inst.observation);
            if (!s.is_none())
                scene = py::module_::import("json").attr("dumps")(s).cast<std::string>();
        } catch (py::error_already_set& e) {
            failPython("render_scene", e);
        }
    }
    out.text(scene).text(caption(inst));
}

std::string PythonHost::caption(Instance& inst)
{
    if (!py::hasattr(inst.env, "caption"))
        return {};
    try {
        return py::str(inst.env.attr("caption")(inst.observation));
    } catch (py::error_already_set& e) {
        failPython("caption", e);
    }
}

} // namespace ltlens::pyhost
