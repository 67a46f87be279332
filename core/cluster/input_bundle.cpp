#include "input_bundle.h"

#include "env/python/python_environment.h"
#include "env/registry.h"
#include "ltlens/version.h"
#include "util/errors.h"
#include "util/input_file.h"
#include "util/sha256.h"

#include <algorithm>
#include <fstream>
#include <system_error>

namespace ltlens::cluster {

using nlohmann::json;

namespace {

// The largest input file a bundle carries: policy files and plugins are the big ones.
constexpr std::uintmax_t kMaxInputBytes = 512ull << 20;

std::string absolutePath(const std::filesystem::path& p)
{
    std::error_code ec;
    const auto a = std::filesystem::absolute(p, ec);
    return (ec ? p : a).lexically_normal().string();
}

InputFile fileInput(const std::string& role, const std::filesystem::path& path)
{
    InputFile f;
    f.role = role;
    f.path = absolutePath(path);
    checkInputFile(path, role, kMaxInputBytes);
    f.sha256 = sha256OfFile(path);
    return f;
}

} // namespace

std::vector<InputFile> inputsOf(const Experiment& ex,
                                const std::optional<std::filesystem::path>& policy)
{
    std::vector<InputFile> out;
    if (!ex.file.empty())
        out.push_back(fileInput("experiment", ex.file));
    if (policy)
        out.push_back(fileInput("policy", *policy));
    else if (ex.target.policy)
        out.push_back(fileInput("policy", *ex.target.policy));
    const auto& env = ex.environment;
    if (env.type == env::kPluginType)
        out.push_back(fileInput("plugin", env.plugin));
    if (env.type == env::python::kPythonType)
        out.push_back({"python sources", absolutePath(env.plugin), env.pluginHash, {}});
    if (env.builtin) {
        const json settings = json::parse(env.settingsJson);
        for (const auto& name : env.builtin->fileSettings)
            if (const auto it = settings.find(name); it != settings.end() && it->is_string())
                out.push_back(fileInput("setting " + name, it->get<std::string>()));
    }
    return out;
}

InputBundle bundleOf(const Experiment& ex, const std::optional<std::filesystem::path>& policy)
{
    InputBundle b;
    b.program = programIdentity();
    b.files = inputsOf(ex, policy);
    for (auto& f : b.files)
        if (f.role != "python sources")
            f.bytes = readInputFile(f.path, f.role, kMaxInputBytes);
    return b;
}

json toJson(const InputBundle& b)
{
    json files = json::array();
    for (const auto& f : b.files)
        files.push_back(
            {{"role", f.role},
             {"path", f.path},
             {"sha256", f.sha256},
             {"bytes", json::binary(std::vector<std::uint8_t>(f.bytes.begin(), f.bytes.end()))}});
    return {{"program", b.program}, {"files", files}};
}

InputBundle bundleFromJson(const json& j)
{
    InputBundle b;
    try {
        b.program = j.at("program").get<std::string>();
        for (const auto& f : j.at("files")) {
            InputFile file;
            file.role = f.at("role").get<std::string>();
            file.path = f.at("path").get<std::string>();
            file.sha256 = f.at("sha256").get<std::string>();
            const auto& bytes = f.at("bytes").get_binary();
            file.bytes.assign(bytes.begin(), bytes.end());
            b.files.push_back(std::move(file));
        }
    } catch (const json::exception& e) {
        throw InputError(std::string("the inputs rank 0 sent: ") + e.what());
    }
    for (const auto& f : b.files)
        if (f.role != "python sources" && sha256Hex(f.bytes) != f.sha256)
            throw InputError("the inputs rank 0 sent: " + f.role + " " + f.path +
                             " arrived damaged (SHA-256 differs)");
    return b;
}

std::filesystem::path stagedPath(const std::filesystem::path& root, const std::string& path)
{
    return root / std::filesystem::path(path).relative_path();
}

void stageBundle(const InputBundle& b, const std::filesystem::path& root)
{
    for (const auto& f : b.files) {
        if (f.role == "python sources")
            continue;
        const auto to = stagedPath(root, f.path);
        std::error_code ec;
        std::filesystem::create_directories(to.parent_path(), ec);
        std::ofstream out(to, std::ios::binary | std::ios::trunc);
        out.write(f.bytes.data(), static_cast<std::streamsize>(f.bytes.size()));
        if (!out.flush())
            throw InputError("cannot write the inputs rank 0 sent to " + to.string());
        // A plugin is loaded from its copy.
        if (f.role == "plugin")
            std::filesystem::permissions(to, std::filesystem::perms::owner_all, ec);
    }
}

std::string programIdentity()
{
    return std::string(kVersion) + " " + sha256OfFile("/proc/self/exe");
}

std::string compareInputs(const std::vector<InputFile>& rank0, const std::vector<InputFile>& here)
{
    for (const auto& a : rank0) {
        const InputFile* b = nullptr;
        for (const auto& h : here)
            if (h.role == a.role)
                b = &h;
        if (!b)
            return "rank 0 reads a " + a.role + " (" + a.path + ") that this rank does not";
        if (b->sha256 != a.sha256)
            return "its " + a.role + " " + b->path + " differs from rank 0's " + a.path +
                   " (SHA-256 " + b->sha256.substr(0, 12) + " against " + a.sha256.substr(0, 12) +
                   ")";
    }
    for (const auto& h : here)
        if (std::none_of(rank0.begin(), rank0.end(),
                         [&](const auto& a) { return a.role == h.role; }))
            return "it reads a " + h.role + " (" + h.path + ") that rank 0 does not";
    return {};
}

} // namespace ltlens::cluster
