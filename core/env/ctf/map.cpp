#include "ctf_model.h"
#include "util/errors.h"
#include "util/input_file.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace ltlens::env::ctf {

namespace {

constexpr int kMaxCode = static_cast<int>(CellCode::Obstacle);
// Larger map files are refused before they are read: a map the exact model can hold is far
// smaller (32000 free cells of 25 characters at most).
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t(16) << 20;

struct Token {
    std::string_view text;
    int column = 0; // 1-based character column
};

std::vector<Token> tokensOf(std::string_view line)
{
    std::vector<Token> out;
    size_t k = 0;
    while (k < line.size()) {
        while (k < line.size() && std::isspace(static_cast<unsigned char>(line[k])))
            ++k;
        const size_t start = k;
        while (k < line.size() && !std::isspace(static_cast<unsigned char>(line[k])))
            ++k;
        if (k > start)
            out.push_back({line.substr(start, k - start), static_cast<int>(start) + 1});
    }
    return out;
}

// Maps written by numpy.savetxt come as "1.000000000000000000e+00", so integral floats are
// accepted; anything else would silently round to the wrong cell kind.
std::optional<int> integerOf(std::string_view text)
{
    const char* first = text.data();
    const char* last = text.data() + text.size();
    int value = 0;
    auto [end, ec] = std::from_chars(first, last, value);
    if (ec == std::errc() && end == last)
        return value;
    double real = 0.0;
    auto [realEnd, realEc] = std::from_chars(first, last, real);
    if (realEc != std::errc() || realEnd != last || !std::isfinite(real) ||
        real != std::floor(real) || std::abs(real) > 1e9)
        return std::nullopt;
    return static_cast<int>(real);
}

// A token as it may appear in a message: a file of another kind (a binary, a policy) must not
// have its bytes echoed to the terminal, so at most 20 printable ASCII characters.
std::string excerpt(std::string_view text)
{
    constexpr size_t kMax = 20;
    std::string out;
    for (const char ch : text.substr(0, kMax)) {
        const auto u = static_cast<unsigned char>(ch);
        out += u >= 0x20 && u < 0x7f ? ch : '?';
    }
    if (text.size() > kMax)
        out += "...";
    return out;
}

std::string where(const std::string& fileName, int line, int column = 0)
{
    std::string out = fileName + ":" + std::to_string(line);
    if (column > 0)
        out += ":" + std::to_string(column);
    return out;
}

} // namespace

Map Map::load(const std::filesystem::path& file)
{
    return parse(readInputFile(file, "map", kMaxFileBytes), file.string());
}

Map Map::parse(const std::string& text, const std::string& fileName)
{
    Map map;
    map.m_fileName = fileName;

    struct Position {
        int line = 0;
        int column = 0;
    };
    std::optional<Position> blueFlagAt;
    std::optional<Position> redFlagAt;
    int firstRowLine = 0;
    int blankLine = 0; // the first blank line after the grid started, 0 if none yet

    std::string_view rest(text);
    int lineNumber = 0;
    while (!rest.empty()) {
        const size_t end = rest.find('\n');
        std::string_view line = rest.substr(0, end);
        rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
        ++lineNumber;

        const std::vector<Token> tokens = tokensOf(line);
        if (tokens.empty()) {
            if (map.m_rows > 0 && blankLine == 0)
                blankLine = lineNumber;
            continue;
        }
        // A blank line inside the grid most likely means two maps or a truncated edit.
        if (blankLine > 0)
            throw InputError(where(fileName, blankLine) + ": blank line inside the grid");
        if (map.m_rows == 0) {
            map.m_cols = static_cast<int>(tokens.size());
            firstRowLine = lineNumber;
        } else if (static_cast<int>(tokens.size()) != map.m_cols) {
            throw InputError(where(fileName, lineNumber) + ": row has " +
                             std::to_string(tokens.size()) + " cells, expected " +
                             std::to_string(map.m_cols));
        }
        for (size_t k = 0; k < tokens.size(); ++k) {
            const Token& t = tokens[k];
            const std::optional<int> value = integerOf(t.text);
            if (!value)
                throw InputError(where(fileName, lineNumber, t.column) + ": '" + excerpt(t.text) +
                                 "' is not an integer cell code");
            if (*value < 0 || *value > kMaxCode)
                throw InputError(where(fileName, lineNumber, t.column) + ": unknown cell code " +
                                 std::to_string(*value) + " (known: 0 to 8)");
            const auto code = static_cast<CellCode>(*value);
            const Cell cell{map.m_rows, static_cast<int>(k)};
            if (code == CellCode::BlueFlag || code == CellCode::RedFlag) {
                const bool blue = code == CellCode::BlueFlag;
                std::optional<Position>& seen = blue ? blueFlagAt : redFlagAt;
                if (seen)
                    throw InputError(where(fileName, lineNumber, t.column) + ": second " +
                                     (blue ? "blue" : "red") + " flag (the first is at " +
                                     std::to_string(seen->line) + ":" +
                                     std::to_string(seen->column) + ")");
                seen = Position{lineNumber, t.column};
                (blue ? map.m_blueFlag : map.m_redFlag) = cell;
            }
            map.m_codes.push_back(code);
        }
        ++map.m_rows;
    }

    if (map.m_rows == 0)
        throw InputError(fileName + ": empty map file");
    if (map.m_cols % 2 != 0)
        throw InputError(where(fileName, firstRowLine) + ": the map is " +
                         std::to_string(map.m_cols) + " cells wide; the width must be even");
    if (!blueFlagAt)
        throw InputError(fileName + ": no blue flag (code 6)");
    if (!redFlagAt)
        throw InputError(fileName + ": no red flag (code 7)");

    map.m_index.assign(map.m_codes.size(), -1);
    for (int r = 0; r < map.m_rows; ++r) {
        for (int c = 0; c < map.m_cols; ++c) {
            if (map.code({r, c}) == CellCode::Obstacle)
                continue;
            map.m_index[static_cast<size_t>(r * map.m_cols + c)] =
                static_cast<int>(map.m_free.size());
            map.m_free.push_back({r, c});
        }
    }

    const auto onBorder = [&map](Cell c, bool red) {
        if (!(red ? map.inRedTerritory(c) : map.inBlueTerritory(c)))
            return false;
        const Cell neighbours[] = {
            {c.row, c.col - 1}, {c.row - 1, c.col}, {c.row, c.col + 1}, {c.row + 1, c.col}};
        for (const Cell n : neighbours) {
            if (!map.inside(n))
                continue;
            if (map.code(n) == CellCode::Obstacle ||
                (red ? map.inBlueTerritory(n) : map.inRedTerritory(n)))
                return true;
        }
        return false;
    };
    for (const Cell c : map.m_free) {
        if (onBorder(c, true))
            map.m_redBorder.push_back(c);
        if (onBorder(c, false))
            map.m_blueBorder.push_back(c);
    }
    return map;
}

CellCode Map::code(Cell c) const
{
    if (!inside(c))
        throw std::out_of_range("Map::code: cell (" + std::to_string(c.row) + ", " +
                                std::to_string(c.col) + ") is outside the grid");
    return m_codes[static_cast<size_t>(c.row * m_cols + c.col)];
}

bool Map::isFree(Cell c) const
{
    return inside(c) && code(c) != CellCode::Obstacle;
}

bool Map::inBlueTerritory(Cell c) const
{
    if (!inside(c))
        return false;
    const CellCode k = code(c);
    return k == CellCode::BlueBackground || k == CellCode::BlueFlag;
}

bool Map::inRedTerritory(Cell c) const
{
    if (!inside(c))
        return false;
    const CellCode k = code(c);
    return k == CellCode::RedBackground || k == CellCode::RedFlag;
}

int Map::cellIndex(Cell c) const
{
    if (!inside(c))
        return -1;
    return m_index[static_cast<size_t>(c.row * m_cols + c.col)];
}

} // namespace ltlens::env::ctf
