#include "user_code_log.h"

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <mutex>
#include <system_error>

namespace ltlens {

namespace fs = std::filesystem;

fs::path userCodeLogFile()
{
    fs::path dir;
    if (const char* given = std::getenv("LTLENS_LOG_DIR"); given && *given)
        dir = given;
    else if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state)
        dir = fs::path(state) / "ltlens";
    else if (const char* home = std::getenv("HOME"); home && *home)
        dir = fs::path(home) / ".local" / "state" / "ltlens";
    else
        return {};
    return dir / "python.log";
}

fs::path appendToUserCodeLog(const std::string& line, const std::string& details)
{
    if (details.empty())
        return {};
    const fs::path file = userCodeLogFile();
    if (file.empty())
        return {};
    static std::mutex mutex; // several worker threads may fail at once
    const std::lock_guard lock(mutex);
    std::error_code ec;
    fs::create_directories(file.parent_path(), ec);
    std::ofstream out(file, std::ios::app);
    if (!out)
        return {};
    const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S", std::gmtime(&now));
    out << "== " << stamp << " UTC: " << line << "\n" << details;
    if (details.back() != '\n')
        out << '\n';
    return out ? file : fs::path();
}

} // namespace ltlens
