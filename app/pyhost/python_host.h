#pragma once

// The Python side of a `python` environment: an embedded interpreter that imports the user's
// module and answers ltlens' requests (core/env/python/wire.h) about instances of its class.
// ltlens starts one such process per worker thread, so that no two threads share a GIL.

#include "env/python/wire.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <pybind11/embed.h>

namespace ltlens::pyhost {

namespace py = pybind11;

// A request that failed: one line (the module, the method, the exception's type and message)
// and the Python traceback, when there is one.
struct Failure {
    std::string line;
    std::string traceback;
};

class PythonHost {
public:
    // Answers one request; a failure becomes a Status::Error reply.
    std::string handle(const std::string& request);

private:
    struct Instance {
        py::object env;
        py::object observation; // the last one, for render_scene and caption
    };

    std::string describe(const std::string& configJson);
    std::uint32_t create();
    void reset(env::python::Reader& in, env::python::Writer& out);
    void step(env::python::Reader& in, env::python::Writer& out);
    void scene(env::python::Reader& in, env::python::Writer& out);
    std::string caption(Instance& inst);

    void configure(const std::string& configJson);
    py::object construct(const std::string& doing);
    py::dict describeEnvironment(py::object probe);
    Instance& instance(std::uint32_t id);
    void writeObservation(py::handle obs, const char* method, env::python::Writer& out);
    // reset(seed=...) checked for Gymnasium's (obs, info); the observation.
    py::object resetObservation(py::handle env, std::uint64_t seed);
    py::object featureValues(py::handle env, py::handle obs);
    void writeFeatures(py::handle values, env::python::Writer& out);
    py::object actionObject(const std::vector<float>& action);
    [[noreturn]] void fail(const std::string& method, const std::string& what) const;
    [[noreturn]] void failPython(const std::string& method, py::error_already_set& e) const;

    bool m_configured = false;
    std::string m_label; // module.Class
    py::object m_class;
    py::dict m_settings;
    py::object m_featuresFunction; // none: the class's features method
    std::string m_featuresLabel;
    std::vector<std::string> m_featureNames;
    size_t m_observationSize = 0;
    bool m_discrete = true;
    int m_actionSize = 0;
    std::vector<py::ssize_t> m_actionShape;
    std::vector<double> m_low, m_high; // box bounds when finite: [-1, 1] maps onto them
    std::map<std::uint32_t, Instance> m_instances;
    std::uint32_t m_next = 1;
};

} // namespace ltlens::pyhost
