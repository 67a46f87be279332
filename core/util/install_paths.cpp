#include "install_paths.h"

#include <algorithm>
#include <cstdlib>
#include <system_error>

#ifndef LTLENS_SOURCE_RESOURCES
#define LTLENS_SOURCE_RESOURCES ""
#endif

namespace ltlens {

namespace fs = std::filesystem;

namespace {

bool isDirectory(const fs::path& p)
{
    std::error_code ec;
    return !p.empty() && fs::is_directory(p, ec);
}

// PREFIX for a program in PREFIX/bin; empty otherwise.
fs::path installPrefix()
{
    const fs::path dir = programDirectory();
    if (dir.filename() != "bin")
        return {};
    return dir.parent_path();
}

} // namespace

fs::path programDirectory()
{
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe.parent_path();
}

fs::path bundledDataDirectory()
{
    if (const char* env = std::getenv("LTLENS_DATA_DIR"); env && *env)
        return isDirectory(env) ? fs::path(env) : fs::path();
    if (const fs::path prefix = installPrefix(); !prefix.empty()) {
        const fs::path shared = prefix / "share" / "ltlens";
        if (isDirectory(shared / "experiments"))
            return shared;
    }
    // A build tree: its programs are not in a bin/ folder, and the sources are where they were
    // built from.
    const fs::path source(LTLENS_SOURCE_RESOURCES);
    if (isDirectory(source / "experiments"))
        return source;
    return {};
}

fs::path installedPluginDirectory()
{
    const fs::path prefix = installPrefix();
    const fs::path plugins = prefix / "lib" / "ltlens" / "plugins";
    return !prefix.empty() && isDirectory(plugins) ? plugins : fs::path();
}

fs::path bundledExperiment(const std::string& name)
{
    if (name.empty() || name.find('/') != std::string::npos)
        return {};
    const fs::path data = bundledDataDirectory();
    if (data.empty())
        return {};
    fs::path file = data / "experiments" / name;
    if (file.extension() != ".json")
        file += ".json";
    std::error_code ec;
    return fs::is_regular_file(file, ec) ? file : fs::path();
}

std::vector<fs::path> bundledExperiments()
{
    std::vector<fs::path> out;
    const fs::path data = bundledDataDirectory();
    if (data.empty())
        return out;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(data / "experiments", ec))
        if (entry.path().extension() == ".json")
            out.push_back(entry.path());
    std::sort(out.begin(), out.end());
    return out;
}

} // namespace ltlens
