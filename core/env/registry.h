#pragma once

#include <ltlens/environment.h>

#include <filesystem>
#include <string>
#include <vector>

namespace ltlens::search {
struct ExactHooks;
}

namespace ltlens::env {

// A built-in environment type: its SDK descriptor (settings, features, actions, simulator,
// scene), and for an environment with an enumerated model the hooks of its exact path.
struct RegisteredType {
    std::string name;
    const EnvironmentType* type = nullptr;
    const search::ExactHooks* exact = nullptr;
    // Settings given as fields of "environment" itself instead of inside "settings" (the older
    // form of capture-the-flag's experiments, kept so that their files and stored keys stay).
    std::vector<std::string> inlineSettings;
    // Settings that name files: resolved against the experiment's folder, written back relative
    // to it, and keyed in the run store by the file's content.
    std::vector<std::string> fileSettings;
    // Input features of the learners' networks besides the observation (learner.ppo.features),
    // which the environment's own learner task computes.
    std::vector<std::string> inputFeatures;
};

// The built-in environments, in the order users see them (builtins.cpp is the one list).
// Plugins are loaded by loadPlugin.
const std::vector<RegisteredType>& builtinEnvironments();
// nullptr when no built-in has this name.
const RegisteredType* findBuiltin(const std::string& name);
// "ctf, parking, navigation", for error messages.
std::string builtinNames();

// One label per action (discrete) or dimension (box): the environment's names, completed with
// "action k" or "dimension k" where it gives fewer.
std::vector<std::string> actionLabels(const ActionSpace& space);

// The environment name a policy file of this type carries in ltlens_env.
inline const char* kPluginType = "plugin";

// A plugin loaded for the life of the process (its descriptor and code live in it).
struct LoadedPlugin {
    std::filesystem::path file; // absolute
    std::string contentHash;    // SHA-256 of the file: part of every evaluation key
    const EnvironmentType* type = nullptr;
};

// Where a plugin named in an experiment lives: an absolute path as is; a path with a '/'
// relative to the experiment file's folder; a bare file name searched along LTLENS_PLUGIN_PATH
// (':'-separated folders), then next to the experiment. InputError naming `field` when none
// exists.
std::filesystem::path resolvePlugin(const std::string& given,
                                    const std::filesystem::path& experimentFile,
                                    const std::string& field);

// Loads (once per file) and checks a plugin: a shared library with the entry point
// ltlens_environment_plugin, built for this SDK version, with a named descriptor. InputError with
// one line naming the file otherwise.
const LoadedPlugin& loadPlugin(const std::filesystem::path& file);

} // namespace ltlens::env
