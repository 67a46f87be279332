#pragma once

// The messages between ltlens and its Python host process (ltlens-pyhost), which runs the user's
// Gymnasium-style class. Each message is a frame: a 32-bit length, then the payload. A request
// starts with an Op byte, a reply with a Status byte. Numbers travel in the machine's own byte
// order: both ends are the same build on the same machine.

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ltlens::env::python {

enum class Op : std::uint8_t {
    Describe = 1, // json config -> json description (imports the module, probes one episode)
    Create = 2,   // -> u32 instance
    Reset = 3,    // u32 instance, u64 seed -> f32s observation, f64s features
    Step = 4,     // u32 instance, f32s action -> u8 flags, f64 reward, f32s obs, f64s features
    Scene = 5,    // u32 instance -> json scene (or ""), caption
    Close = 6,    // u32 instance -> nothing
    Caption = 7,  // u32 instance -> caption (or ""), without drawing the scene
};

enum class Status : std::uint8_t { Ok = 0, Error = 1 };

// Step flags.
inline constexpr std::uint8_t kTerminated = 1;
inline constexpr std::uint8_t kTruncated = 2;
inline constexpr std::uint8_t kSuccess = 4;
inline constexpr std::uint8_t kFailure = 8;

// A frame that does not parse: the other end is not the host this build expects.
class WireError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class Writer {
public:
    Writer& u8(std::uint8_t v) { return raw(&v, sizeof v); }
    Writer& u32(std::uint32_t v) { return raw(&v, sizeof v); }
    Writer& u64(std::uint64_t v) { return raw(&v, sizeof v); }
    Writer& f64(double v) { return raw(&v, sizeof v); }
    Writer& floats(std::span<const float> v);
    Writer& doubles(std::span<const double> v);
    Writer& text(std::string_view s);
    const std::string& bytes() const { return m_bytes; }
    void clear() { m_bytes.clear(); }

private:
    Writer& raw(const void* p, size_t n);
    std::string m_bytes;
};

class Reader {
public:
    explicit Reader(std::string_view bytes)
        : m_bytes(bytes)
    {}
    std::uint8_t u8();
    std::uint32_t u32();
    std::uint64_t u64();
    double f64();
    // Reads a length-prefixed array into `out` (resized).
    void floats(std::vector<float>& out);
    void doubles(std::vector<double>& out);
    std::string text();
    bool atEnd() const { return m_at == m_bytes.size(); }

private:
    void raw(void* p, size_t n);
    std::string_view m_bytes;
    size_t m_at = 0;
};

// Blocking frame I/O on a stream socket. writeFrame throws WireError when the peer is gone;
// readFrame returns nothing at end of stream.
void writeFrame(int fd, const std::string& payload);
std::optional<std::string> readFrame(int fd);

} // namespace ltlens::env::python
