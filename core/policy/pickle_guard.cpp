#include "pickle_guard.h"

#include <cstdint>

namespace ltlens::policy {

namespace {

std::uint64_t littleEndian(std::string_view bytes, size_t at, int width)
{
    std::uint64_t v = 0;
    for (int k = width - 1; k >= 0; --k)
        v = (v << 8) | static_cast<unsigned char>(bytes[at + static_cast<size_t>(k)]);
    return v;
}

// Argument layout of a pickle opcode (protocols 0-5).
enum class Arg { None, Fixed, Counted, Line, TwoLines, Unknown };
struct Layout {
    Arg arg = Arg::Unknown;
    int width = 0; // Fixed: argument bytes; Counted: bytes of the length field
};

Layout layoutOf(unsigned char op)
{
    switch (op) {
    // no argument
    case '(':
    case '.':
    case '0':
    case '1':
    case '2':
    case 'N':
    case ')':
    case ']':
    case '}':
    case 'a':
    case 'e':
    case 's':
    case 'u':
    case 't':
    case 'R':
    case 'b':
    case 'Q':
    case 'l':
    case 'd':
    case 'o':
    case 0x81:
    case 0x85:
    case 0x86:
    case 0x87:
    case 0x88:
    case 0x89:
    case 0x8f:
    case 0x90:
    case 0x91:
    case 0x92:
    case 0x93:
    case 0x94:
    case 0x97:
    case 0x98:
        return {Arg::None, 0};
    case 0x80:
    case 'q':
    case 'h':
    case 'K':
        return {Arg::Fixed, 1};
    case 'M':
        return {Arg::Fixed, 2};
    case 'J':
    case 'r':
    case 'j':
        return {Arg::Fixed, 4};
    case 'G':
    case 0x95:
        return {Arg::Fixed, 8};
    case 'U':
    case 'C':
    case 0x8c:
    case 0x8a:
        return {Arg::Counted, 1};
    case 'T':
    case 'X':
    case 'B':
    case 0x8b:
        return {Arg::Counted, 4};
    case 0x8d:
    case 0x8e:
    case 0x96:
        return {Arg::Counted, 8};
    case 'I':
    case 'L':
    case 'F':
    case 'S':
    case 'V':
    case 'P':
    case 'p':
    case 'g':
        return {Arg::Line, 0};
    case 'c':
    case 'i':
        return {Arg::TwoLines, 0};
    default:
        return {};
    }
}

} // namespace

std::optional<std::string> pickleLengthProblem(std::string_view p)
{
    size_t at = 0;
    auto past = [&](std::uint64_t need) {
        return "a length of " + std::to_string(need) + " bytes at offset " + std::to_string(at) +
               " runs past the end of the " + std::to_string(p.size()) + "-byte pickle";
    };
    while (at < p.size()) {
        const auto op = static_cast<unsigned char>(p[at]);
        ++at;
        if (op == '.')
            return std::nullopt; // STOP
        const Layout l = layoutOf(op);
        switch (l.arg) {
        case Arg::Unknown:
            return std::nullopt; // the unpickler decides
        case Arg::None:
            break;
        case Arg::Fixed:
            if (at + static_cast<size_t>(l.width) > p.size())
                return past(static_cast<std::uint64_t>(l.width));
            at += static_cast<size_t>(l.width);
            break;
        case Arg::Counted: {
            if (at + static_cast<size_t>(l.width) > p.size())
                return past(static_cast<std::uint64_t>(l.width));
            const std::uint64_t n = littleEndian(p, at, l.width);
            at += static_cast<size_t>(l.width);
            if (n > p.size() - at)
                return past(n);
            at += static_cast<size_t>(n);
            break;
        }
        case Arg::Line:
        case Arg::TwoLines:
            for (int line = 0; line < (l.arg == Arg::TwoLines ? 2 : 1); ++line) {
                const size_t nl = p.find('\n', at);
                if (nl == std::string_view::npos)
                    return std::nullopt;
                at = nl + 1;
            }
            break;
        }
    }
    return std::nullopt;
}

} // namespace ltlens::policy
