#pragma once

#include <ltlens/environment.h>

#include <filesystem>
#include <string>
#include <vector>

namespace ltlens::env {

// An environment type ltlens knows: simulator-backed (an SDK descriptor, built in or from a
// plugin), or exact (capture-the-flag's enumerated model, prepared by the search layer).
struct RegisteredType {
    std::string name;
    const EnvironmentType* simulator = nullptr;
    bool exact = false;
};

// The built-in environments, in the order users see them (builtins.cpp is the one list).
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
