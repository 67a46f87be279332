#include "wire.h"

#include <cerrno>
#include <cstring>

#include <sys/socket.h>
#include <unistd.h>

namespace ltlens::env::python {

namespace {

// Frames above this are refused rather than allocated: no observation or scene is that big.
constexpr std::uint32_t kMaxFrame = 256u << 20;

void writeAll(int fd, const char* p, size_t n)
{
    while (n > 0) {
        // MSG_NOSIGNAL: a host that died must become an error here, not SIGPIPE for ltlens.
        const ssize_t k = ::send(fd, p, n, MSG_NOSIGNAL);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            throw WireError(std::string("the connection closed (") + std::strerror(errno) + ")");
        p += k;
        n -= static_cast<size_t>(k);
    }
}

// False at a clean end of stream before the first byte.
bool readAll(int fd, char* p, size_t n)
{
    size_t got = 0;
    while (got < n) {
        const ssize_t k = ::read(fd, p + got, n - got);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0)
            throw WireError(std::string("reading failed (") + std::strerror(errno) + ")");
        if (k == 0) {
            if (got == 0)
                return false;
            throw WireError("the connection closed inside a message");
        }
        got += static_cast<size_t>(k);
    }
    return true;
}

} // namespace

Writer& Writer::raw(const void* p, size_t n)
{
    m_bytes.append(static_cast<const char*>(p), n);
    return *this;
}

Writer& Writer::floats(std::span<const float> v)
{
    u32(static_cast<std::uint32_t>(v.size()));
    return raw(v.data(), v.size_bytes());
}

Writer& Writer::doubles(std::span<const double> v)
{
    u32(static_cast<std::uint32_t>(v.size()));
    return raw(v.data(), v.size_bytes());
}

Writer& Writer::text(std::string_view s)
{
    u32(static_cast<std::uint32_t>(s.size()));
    return raw(s.data(), s.size());
}

void Reader::raw(void* p, size_t n)
{
    if (m_bytes.size() - m_at < n)
        throw WireError("a message ended early");
    std::memcpy(p, m_bytes.data() + m_at, n);
    m_at += n;
}

std::uint8_t Reader::u8()
{
    std::uint8_t v = 0;
    raw(&v, sizeof v);
    return v;
}

std::uint32_t Reader::u32()
{
    std::uint32_t v = 0;
    raw(&v, sizeof v);
    return v;
}

std::uint64_t Reader::u64()
{
    std::uint64_t v = 0;
    raw(&v, sizeof v);
    return v;
}

double Reader::f64()
{
    double v = 0;
    raw(&v, sizeof v);
    return v;
}

void Reader::floats(std::vector<float>& out)
{
    const std::uint32_t n = u32();
    if ((m_bytes.size() - m_at) / sizeof(float) < n)
        throw WireError("a message ended early");
    out.resize(n);
    raw(out.data(), n * sizeof(float));
}

void Reader::doubles(std::vector<double>& out)
{
    const std::uint32_t n = u32();
    if ((m_bytes.size() - m_at) / sizeof(double) < n)
        throw WireError("a message ended early");
    out.resize(n);
    raw(out.data(), n * sizeof(double));
}

std::string Reader::text()
{
    const std::uint32_t n = u32();
    if (m_bytes.size() - m_at < n)
        throw WireError("a message ended early");
    std::string s(m_bytes.substr(m_at, n));
    m_at += n;
    return s;
}

void writeFrame(int fd, const std::string& payload)
{
    const auto n = static_cast<std::uint32_t>(payload.size());
    std::string frame(reinterpret_cast<const char*>(&n), sizeof n);
    frame += payload;
    writeAll(fd, frame.data(), frame.size());
}

std::optional<std::string> readFrame(int fd)
{
    std::uint32_t n = 0;
    if (!readAll(fd, reinterpret_cast<char*>(&n), sizeof n))
        return std::nullopt;
    if (n > kMaxFrame)
        throw WireError("a message of " + std::to_string(n) + " bytes is too large");
    std::string payload(n, '\0');
    if (n > 0 && !readAll(fd, payload.data(), n))
        throw WireError("the connection closed inside a message");
    return payload;
}

} // namespace ltlens::env::python
