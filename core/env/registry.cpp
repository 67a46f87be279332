#include "registry.h"

#include "util/errors.h"
#include "util/install_paths.h"
#include "util/sha256.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include <dlfcn.h>
#include <ltlens/plugin.h>

namespace ltlens::env {

const RegisteredType* findBuiltin(const std::string& name)
{
    for (const auto& t : builtinEnvironments())
        if (t.name == name)
            return &t;
    return nullptr;
}

std::string builtinNames()
{
    std::string out;
    for (const auto& t : builtinEnvironments())
        out += (out.empty() ? "" : ", ") + t.name;
    return out;
}

std::vector<std::string> actionLabels(const ActionSpace& space)
{
    auto names = space.names;
    for (int k = static_cast<int>(names.size()); k < space.size; ++k)
        names.push_back((space.discrete() ? "action " : "dimension ") + std::to_string(k));
    names.resize(static_cast<size_t>(std::max(0, space.size)));
    return names;
}

namespace {

// LTLENS_PLUGIN_PATH's folders, then the installed package's plugin folder (which error
// messages list with them).
std::vector<std::filesystem::path> pluginPath()
{
    std::vector<std::filesystem::path> out;
    if (const char* value = std::getenv("LTLENS_PLUGIN_PATH")) {
        std::stringstream in(value);
        std::string folder;
        while (std::getline(in, folder, ':'))
            if (!folder.empty())
                out.emplace_back(folder);
    }
    if (auto installed = installedPluginDirectory(); !installed.empty())
        out.push_back(std::move(installed));
    return out;
}

bool isFile(const std::filesystem::path& p)
{
    std::error_code ec;
    return std::filesystem::is_regular_file(p, ec);
}

std::filesystem::path absolutePath(const std::filesystem::path& p)
{
    std::error_code ec;
    auto a = std::filesystem::absolute(p, ec);
    return (ec ? p : a).lexically_normal();
}

} // namespace

std::filesystem::path resolvePlugin(const std::string& given,
                                    const std::filesystem::path& experimentFile,
                                    const std::string& field)
{
    const std::filesystem::path p(given);
    const auto folder = experimentFile.parent_path();
    if (p.is_absolute() || given.find('/') != std::string::npos) {
        const auto resolved = p.is_absolute() || folder.empty() ? p : folder / p;
        if (!isFile(resolved))
            throw InputError(field + ": plugin " + resolved.lexically_normal().string() +
                             " not found");
        return absolutePath(resolved);
    }
    std::string searched;
    for (const auto& dir : pluginPath()) {
        if (isFile(dir / p))
            return absolutePath(dir / p);
        searched += (searched.empty() ? "" : ":") + dir.string();
    }
    if (isFile(folder / p))
        return absolutePath(folder / p);
    throw InputError(field + ": plugin '" + given + "' not found (LTLENS_PLUGIN_PATH: " +
                     (searched.empty() ? std::string("unset") : searched) +
                     "; nor next to the experiment)");
}

namespace {

// One line of dlerror(), without the file name it repeats.
std::string loaderError(const std::string& file)
{
    const char* e = dlerror();
    std::string what = e ? e : "unknown error";
    const std::string prefix = file + ": ";
    if (what.rfind(prefix, 0) == 0)
        what = what.substr(prefix.size());
    return what;
}

LoadedPlugin openPlugin(const std::filesystem::path& file)
{
    const std::string name = file.string();
    // RTLD_LOCAL: two plugins may define the same symbols. The handle is never closed: the
    // descriptor, vtables and every environment made from them live in the library.
    void* handle = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle)
        throw InputError(name + ": not a loadable shared library (" + loaderError(name) + ")");
    dlerror();
    void* symbol = dlsym(handle, LTLENS_PLUGIN_ENTRY_NAME);
    if (!symbol)
        throw InputError(name + ": no entry point " LTLENS_PLUGIN_ENTRY_NAME
                                " (define it with LTLENS_ENVIRONMENT_PLUGIN, or build the "
                                "plugin with ltlens_add_environment)");
    const auto entry = reinterpret_cast<LtlensPluginEntry>(symbol);
    const LtlensPluginInfo info = entry();
    if (info.sdkVersion != kSdkVersion)
        throw InputError(name + ": built for ltlens SDK version " +
                         std::to_string(info.sdkVersion) + ", this ltlens has version " +
                         std::to_string(kSdkVersion) + " (rebuild the plugin)");
    const auto* type = static_cast<const EnvironmentType*>(info.descriptor);
    if (!type || type->name.empty() || !type->create)
        throw InputError(name + ": the plugin's descriptor has no name or no create function");
    if (findBuiltin(type->name) || type->name == kPluginType)
        throw InputError(name + ": the plugin's environment is named '" + type->name +
                         "', which is a built-in's name");
    LoadedPlugin out;
    out.file = file;
    out.contentHash = sha256OfFile(file);
    out.type = type;
    return out;
}

} // namespace

const LoadedPlugin& loadPlugin(const std::filesystem::path& file)
{
    static std::mutex mutex;
    static std::map<std::filesystem::path, std::unique_ptr<LoadedPlugin>> loaded;
    const auto key = absolutePath(file);
    std::lock_guard lock(mutex);
    if (auto it = loaded.find(key); it != loaded.end()) {
        // A library cannot be loaded twice under one name: a rebuilt plugin needs a new process,
        // and evaluations must never be keyed by a build that is not the one running.
        if (sha256OfFile(key) != it->second->contentHash)
            throw InputError(key.string() +
                             ": the plugin changed since it was loaded; restart ltlens to use "
                             "the new build");
        return *it->second;
    }
    auto plugin = std::make_unique<LoadedPlugin>(openPlugin(key));
    return *loaded.emplace(key, std::move(plugin)).first->second;
}

} // namespace ltlens::env
