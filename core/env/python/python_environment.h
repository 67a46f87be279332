#pragma once

// The `python` environment type: a user's class with Gymnasium's API (reset(seed=...) ->
// (obs, info), step(action) -> (obs, reward, terminated, truncated, info)) plus features(obs) ->
// dict, run in ltlens-pyhost processes, one per worker thread (docs/environments/python.md).

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <ltlens/environment.h>

namespace ltlens::env::python {

inline const char* kPythonType = "python";

struct PythonConfig {
    std::string module;
    std::string className;
    std::string features; // "module:function"; empty: the class's own features method
    // Folders put before sys.path, in order (absolute).
    std::vector<std::filesystem::path> pythonPath;
    nlohmann::json settings = nlohmann::json::object(); // the class's keyword arguments
    int maxSteps = 0; // 0: the class's spec.max_episode_steps or max_episode_steps
};

// What ltlens keys and names the environment by.
struct PythonEnvironmentInfo {
    std::string name;  // the class's ltlens_name, else module.Class (the ltlens_env of policies)
    std::string label; // module.Class, in errors
    std::vector<std::filesystem::path> sources; // the class's and the features function's files
};

// Imports the module in a first host and reads the class. Throws UserCodeError when the user's
// code fails (import, constructor, reset, features), InputError for anything else wrong; both
// messages say what without naming the experiment file.
std::shared_ptr<const Environment> createPythonEnvironment(const PythonConfig& config,
                                                           PythonEnvironmentInfo& info);

} // namespace ltlens::env::python
