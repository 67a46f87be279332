#include "input_file.h"

#include "errors.h"
#include "memory_limit.h"

#include <cerrno>
#include <cstring>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ltlens {

namespace {

std::string kindOf(mode_t mode)
{
    if (S_ISDIR(mode))
        return "a folder";
    if (S_ISFIFO(mode))
        return "a FIFO";
    if (S_ISCHR(mode))
        return "a character device";
    if (S_ISBLK(mode))
        return "a block device";
    if (S_ISSOCK(mode))
        return "a socket";
    return "not a file";
}

[[noreturn]] void failKind(const std::filesystem::path& path, mode_t mode)
{
    throw InputError(path.string() + ": not a regular file (" + kindOf(mode) + ")");
}

void requireSize(const std::filesystem::path& path, const std::string& what, off_t size,
                 std::uintmax_t maxBytes)
{
    if (size >= 0 && static_cast<std::uintmax_t>(size) <= maxBytes)
        return;
    throw InputError(path.string() + ": " + formatBytes(static_cast<double>(size)) +
                     " is larger than the " + formatBytes(static_cast<double>(maxBytes)) +
                     " limit for " + what + " files");
}

class Descriptor {
public:
    explicit Descriptor(int fd)
        : m_fd(fd)
    {}
    ~Descriptor()
    {
        if (m_fd >= 0)
            ::close(m_fd);
    }
    Descriptor(const Descriptor&) = delete;
    Descriptor& operator=(const Descriptor&) = delete;
    int get() const { return m_fd; }

private:
    int m_fd;
};

} // namespace

void checkInputFile(const std::filesystem::path& path, const std::string& what,
                    std::uintmax_t maxBytes)
{
    // stat, never open: opening a FIFO for reading blocks until a writer comes.
    struct stat before {};
    if (::stat(path.c_str(), &before) != 0) {
        const std::string reason =
            errno == ENOENT ? "" : std::string(" (") + std::strerror(errno) + ")";
        throw InputError(path.string() + ": cannot open the " + what + " file" + reason);
    }
    if (!S_ISREG(before.st_mode))
        failKind(path, before.st_mode);
    requireSize(path, what, before.st_size, maxBytes);
}

std::string readInputFile(const std::filesystem::path& path, const std::string& what,
                          std::uintmax_t maxBytes)
{
    checkInputFile(path, what, maxBytes);
    // O_NONBLOCK so that a file swapped for a FIFO since the stat cannot block the open either;
    // fstat then checks what was actually opened.
    const Descriptor fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
    if (fd.get() < 0)
        throw InputError(path.string() + ": cannot open the " + what + " file (" +
                         std::strerror(errno) + ")");
    struct stat opened {};
    if (::fstat(fd.get(), &opened) != 0)
        throw InputError(path.string() + ": cannot read the " + what + " file (" +
                         std::strerror(errno) + ")");
    if (!S_ISREG(opened.st_mode))
        failKind(path, opened.st_mode);
    requireSize(path, what, opened.st_size, maxBytes);

    std::string bytes;
    bytes.reserve(static_cast<size_t>(opened.st_size));
    char buffer[1 << 16];
    for (;;) {
        const ssize_t n = ::read(fd.get(), buffer, sizeof buffer);
        if (n == 0)
            break;
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw InputError(path.string() + ": cannot read the " + what + " file (" +
                             std::strerror(errno) + ")");
        }
        // A file that grows while it is read is held to the same limit.
        if (bytes.size() + static_cast<size_t>(n) > maxBytes)
            requireSize(path, what, static_cast<off_t>(bytes.size() + static_cast<size_t>(n)),
                        maxBytes);
        bytes.append(buffer, static_cast<size_t>(n));
    }
    return bytes;
}

} // namespace ltlens
