#include "atomic_file.h"

#include "errors.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <random>

#include <fcntl.h>
#include <unistd.h>

namespace ltlens {

namespace {

std::string reason(int error)
{
    return std::strerror(error);
}

[[noreturn]] void cannotWrite(const std::filesystem::path& file, int error)
{
    throw InputError(file.string() + ": cannot write (" + reason(error) + ")");
}

// Unique within the process (counter) and across processes (pid and a random tag), so that two
// runs writing the same folder never share a temporary file.
std::filesystem::path temporaryName(const std::filesystem::path& file)
{
    static std::atomic<unsigned> counter{0};
    static const unsigned tag = std::random_device{}();
    const std::string name = "." + file.filename().string() + ".tmp-" + std::to_string(getpid()) +
                             "-" + std::to_string(tag) + "-" + std::to_string(counter++);
    return file.has_parent_path() ? file.parent_path() / name : std::filesystem::path(name);
}

std::filesystem::path folderOf(const std::filesystem::path& file)
{
    return file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
}

int createExclusive(const std::filesystem::path& file)
{
    int fd;
    do
        fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    while (fd < 0 && errno == EINTR);
    return fd;
}

// 0 or the errno of the first failure; closes fd either way.
int writeAll(int fd, std::string_view text)
{
    int error = 0;
    while (!text.empty()) {
        const ssize_t n = ::write(fd, text.data(), text.size());
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            error = n < 0 ? errno : EIO;
            break;
        }
        text.remove_prefix(static_cast<size_t>(n));
    }
    // Without the fsync a crash after the rename could leave an empty file under the final name.
    if (!error && ::fsync(fd) != 0)
        error = errno;
    if (::close(fd) != 0 && !error)
        error = errno;
    return error;
}

// 0 or errno: flushes a file some other writer produced.
int syncFile(const std::filesystem::path& file)
{
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return errno;
    int error = ::fsync(fd) != 0 ? errno : 0;
    if (::close(fd) != 0 && !error)
        error = errno;
    return error;
}

// Makes the renames durable; a folder that cannot be synced (some file systems) is no error.
void syncFolder(const std::filesystem::path& folder)
{
    const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return;
    (void)::fsync(fd);
    ::close(fd);
}

} // namespace

AtomicFiles::~AtomicFiles()
{
    for (const auto& s : m_staged)
        ::unlink(s.temporary.c_str());
}

void AtomicFiles::stage(const std::filesystem::path& file, std::string_view text)
{
    // Found now, not at the rename, so that the files staged with it are not replaced either.
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec))
        cannotWrite(file, EISDIR);
    const auto temporary = temporaryName(file);
    const int fd = createExclusive(temporary);
    if (fd < 0)
        cannotWrite(file, errno);
    m_staged.push_back({file, temporary, false});
    if (const int error = writeAll(fd, text))
        cannotWrite(file, error);
    m_staged.back().written = true;
}

std::filesystem::path AtomicFiles::temporaryFor(const std::filesystem::path& file)
{
    const auto temporary = temporaryName(file);
    m_staged.push_back({file, temporary, false});
    return temporary;
}

void AtomicFiles::stageWritten(const std::filesystem::path& file)
{
    for (auto& s : m_staged)
        if (s.file == file && !s.written) {
            if (const int error = syncFile(s.temporary))
                cannotWrite(file, error);
            s.written = true;
            return;
        }
    throw InputError(file.string() + ": cannot write (no temporary file was prepared)");
}

void AtomicFiles::commit()
{
    for (const auto& s : m_staged)
        if (!s.written)
            throw InputError(s.file.string() + ": cannot write (it was not written)");
    for (size_t k = 0; k < m_staged.size(); ++k) {
        const auto& s = m_staged[k];
        if (::rename(s.temporary.c_str(), s.file.c_str()) != 0) {
            const int error = errno;
            // The files renamed so far are complete; the rest keep their old versions.
            m_staged.erase(m_staged.begin(), m_staged.begin() + static_cast<long>(k));
            cannotWrite(m_staged.front().file, error);
        }
        syncFolder(folderOf(s.file));
    }
    m_staged.clear();
}

void writeFileAtomically(const std::filesystem::path& file, std::string_view text)
{
    AtomicFiles files;
    files.stage(file, text);
    files.commit();
}

void requireWritableFolder(const std::filesystem::path& folder, const std::string& option)
{
    const std::string where = option + " " + folder.string();
    std::error_code ec;
    if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec))
        throw InputError(where + ": is a file, not a folder");
    std::filesystem::create_directories(folder, ec);
    if (ec)
        throw InputError(folder.string() + ": cannot create the output folder (" + ec.message() +
                         ")");
    const auto probe = temporaryName(folder / "probe");
    const int fd = createExclusive(probe);
    if (fd < 0)
        throw InputError(where + ": cannot write in the folder (" + reason(errno) + ")");
    ::close(fd);
    ::unlink(probe.c_str());
}

void requireWritableFile(const std::filesystem::path& file, const std::string& option)
{
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec))
        throw InputError(option + " " + file.string() + ": is a folder, not a file");
    if (std::filesystem::exists(file, ec) && !std::filesystem::is_regular_file(file, ec))
        throw InputError(option + " " + file.string() + ": is not a regular file");
    const auto probe = temporaryName(file);
    const int fd = createExclusive(probe);
    if (fd < 0)
        throw InputError(option + " " + file.string() + ": cannot write (" + reason(errno) + ")");
    ::close(fd);
    ::unlink(probe.c_str());
}

} // namespace ltlens
