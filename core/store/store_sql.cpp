#include "store_sql.h"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>

#include <unistd.h>

namespace ltlens::store::sql {

std::string nowUtc()
{
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

std::string hostName()
{
    char buf[256] = {};
    if (gethostname(buf, sizeof buf - 1) != 0)
        return "?";
    return buf;
}

bool processAlive(std::int64_t pid)
{
    if (pid <= 0)
        return false;
    return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

std::vector<float> blobFloats(const void* data, int bytes)
{
    std::vector<float> out(static_cast<size_t>(bytes) / sizeof(float));
    if (!out.empty())
        std::memcpy(out.data(), data, out.size() * sizeof(float));
    return out;
}

std::int64_t pragmaInt(const RunStore::Db& db, const char* pragma)
{
    Statement s(db, pragma, "reading the store header");
    return s.step() ? s.integer(0) : 0;
}

} // namespace ltlens::store::sql
