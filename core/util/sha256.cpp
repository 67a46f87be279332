#include "sha256.h"

#include "errors.h"

#include <array>
#include <fstream>
#include <vector>

#include <nettle/sha2.h>

namespace ltlens {

namespace {

// Nettle computes the hash; this only feeds it and spells the result as the store's keys are
// spelled (lower-case hex).
class Sha256 {
public:
    Sha256() { sha256_init(&m_context); }

    void update(const char* data, size_t n)
    {
        sha256_update(&m_context, n, reinterpret_cast<const std::uint8_t*>(data));
    }

    std::string hex()
    {
        std::array<std::uint8_t, SHA256_DIGEST_SIZE> digest{};
        sha256_digest(&m_context, digest.size(), digest.data());
        static const char* digits = "0123456789abcdef";
        std::string out;
        out.reserve(2 * digest.size());
        for (std::uint8_t byte : digest) {
            out += digits[byte >> 4];
            out += digits[byte & 0xf];
        }
        return out;
    }

private:
    sha256_ctx m_context{};
};

} // namespace

std::string sha256Hex(std::string_view bytes)
{
    Sha256 h;
    h.update(bytes.data(), bytes.size());
    return h.hex();
}

std::string sha256OfFile(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw InputError(file.string() + ": cannot open the file");
    Sha256 h;
    std::vector<char> buffer(1 << 16);
    while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        h.update(buffer.data(), static_cast<size_t>(in.gcount()));
    }
    if (in.bad())
        throw InputError(file.string() + ": read error");
    return h.hex();
}

} // namespace ltlens
