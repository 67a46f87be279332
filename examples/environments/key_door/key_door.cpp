// A gridworld with keys and doors: the agent walks (up, right, down, left) to the goal; a door
// opens for the agent that holds its key; lava ends the episode. The map and the slip chance are
// settings. Discrete actions: ltlens trains its candidates with PPO and compares categorical
// action distributions.
//
// This file is an ltlens environment plugin: it includes only the SDK (<ltlens/...>) and the
// standard library, and builds with ltlens_add_environment (see CMakeLists.txt).
//
// Drawn as: walls dark, lava purple, the goal green, keys orange, closed doors red, the agent
// blue.
//
// Map characters: '#' wall, '.' floor, 'S' start, 'G' goal, 'x' lava, 'a'..'f' keys, 'A'..'F'
// the doors they open.

#include <ltlens/plugin.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace {

using namespace ltlens::env;

constexpr int kKinds = 6; // keys 'a'..'f' (doors end at 'F': 'G' is the goal)
constexpr std::array<std::array<int, 2>, 4> kMoves = {{{-1, 0}, {0, 1}, {1, 0}, {0, -1}}};

struct Map {
    int rows = 0, cols = 0;
    std::vector<std::string> cells;
    int startRow = 0, startCol = 0, goalRow = 0, goalCol = 0;
    int keyKinds = 0; // keys 'a' .. 'a' + keyKinds - 1 appear
    char at(int r, int c) const { return cells[size_t(r)][size_t(c)]; }
};

const std::vector<std::string> kDefaultMap = {
    "#########",
    "#S.a#...#",
    "#...A..G#",
    "#...#.x.#",
    "#########",
};

Map readMap(const std::vector<std::string>& lines)
{
    Map m;
    m.cells = lines;
    m.rows = static_cast<int>(lines.size());
    if (m.rows < 3 || m.rows > 64)
        throw SettingsError("map: 3 to 64 rows, not " + std::to_string(m.rows));
    m.cols = static_cast<int>(lines[0].size());
    int starts = 0, goals = 0;
    for (int r = 0; r < m.rows; ++r) {
        if (static_cast<int>(lines[size_t(r)].size()) != m.cols)
            throw SettingsError("map[" + std::to_string(r) + "]: every row needs " +
                                std::to_string(m.cols) + " characters");
        for (int c = 0; c < m.cols; ++c) {
            const char ch = m.at(r, c);
            const bool edge = r == 0 || c == 0 || r == m.rows - 1 || c == m.cols - 1;
            if (edge && ch != '#')
                throw SettingsError("map[" + std::to_string(r) + "]: the border must be walls");
            if (ch == 'S') {
                ++starts;
                m.startRow = r, m.startCol = c;
            } else if (ch == 'G') {
                ++goals;
                m.goalRow = r, m.goalCol = c;
            } else if (ch >= 'a' && ch < 'a' + kKinds) {
                m.keyKinds = std::max(m.keyKinds, ch - 'a' + 1);
            } else if (!(ch >= 'A' && ch < 'A' + kKinds) && ch != '#' && ch != '.' && ch != 'x') {
                throw SettingsError("map[" + std::to_string(r) + "]: unknown cell '" +
                                    std::string(1, ch) + "' (known: # . S G x a-f A-F)");
            }
        }
    }
    if (starts != 1 || goals != 1)
        throw SettingsError("map: needs exactly one S and one G");
    return m;
}

struct Settings {
    Map map = readMap(kDefaultMap);
    int maxSteps = 60;
    double slip = 0.0; // chance that a move goes to a random direction instead
};

struct State {
    int row = 0, col = 0, t = 0;
    unsigned held = 0;   // keys picked up, bit k for 'a' + k
    unsigned opened = 0; // doors opened, bit k for 'A' + k
};

double nearest(const Map& m, int row, int col, const auto& wanted)
{
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r < m.rows; ++r)
        for (int c = 0; c < m.cols; ++c)
            if (wanted(m.at(r, c)))
                best = std::min(best, std::hypot(double(r - row), double(c - col)));
    return std::isfinite(best) ? best : double(m.rows + m.cols);
}

class KeyDoorSimulator final : public Simulator {
public:
    explicit KeyDoorSimulator(const Settings& s)
        : m_s(s)
    {}

    void reset(std::mt19937_64& /*rng*/) override
    {
        m_state = {};
        m_state.row = m_s.map.startRow;
        m_state.col = m_s.map.startCol;
    }

    StepResult step(std::span<const float> action, std::mt19937_64& rng) override
    {
        int a = std::clamp(static_cast<int>(action[0]), 0, 3);
        if (m_s.slip > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng) < m_s.slip)
            a = std::uniform_int_distribution<int>(0, 3)(rng);
        ++m_state.t;
        const int r = m_state.row + kMoves[size_t(a)][0], c = m_state.col + kMoves[size_t(a)][1];
        const char ch = m_s.map.at(r, c);
        if (ch == '#')
            return {};
        if (ch >= 'A' && ch < 'A' + kKinds) {
            const unsigned bit = 1u << (ch - 'A');
            if (!(m_state.held & bit))
                return {}; // a closed door is a wall
            m_state.opened |= bit;
        }
        m_state.row = r;
        m_state.col = c;
        if (ch >= 'a' && ch < 'a' + kKinds)
            m_state.held |= 1u << (ch - 'a');
        StepResult out;
        out.failure = ch == 'x';
        out.success = ch == 'G';
        out.ended = out.failure || out.success;
        out.reward = out.success ? 1.0 : 0.0;
        return out;
    }

    int time() const override { return m_state.t; }

    void observe(std::span<float> obs) const override
    {
        const Map& m = m_s.map;
        size_t k = 0;
        obs[k++] = static_cast<float>(m_state.row) / static_cast<float>(m.rows);
        obs[k++] = static_cast<float>(m_state.col) / static_cast<float>(m.cols);
        obs[k++] = static_cast<float>(m.goalRow - m_state.row) / static_cast<float>(m.rows);
        obs[k++] = static_cast<float>(m.goalCol - m_state.col) / static_cast<float>(m.cols);
        for (int key = 0; key < m.keyKinds; ++key)
            obs[k++] = (m_state.held >> key) & 1u ? 1.0f : 0.0f;
    }

    void features(std::span<double> values) const override
    {
        const Map& m = m_s.map;
        const State& s = m_state;
        values[0] = std::hypot(double(m.goalRow - s.row), double(m.goalCol - s.col));
        values[1] = nearest(m, s.row, s.col, [](char ch) { return ch == 'x'; });
        values[2] = nearest(m, s.row, s.col, [&](char ch) {
            return ch >= 'A' && ch < 'A' + kKinds && !((s.opened >> (ch - 'A')) & 1u);
        });
        int missing = 0;
        for (int key = 0; key < m.keyKinds; ++key)
            missing += (s.held >> key) & 1u ? 0 : 1;
        values[3] = missing;
    }

    std::vector<double> saveState() const override
    {
        return {double(m_state.row), double(m_state.col), double(m_state.t), double(m_state.held),
                double(m_state.opened)};
    }

    void loadState(std::span<const double> v) override
    {
        if (v.size() != 5)
            throw SettingsError("key-door: a state has 5 numbers");
        m_state = {int(v[0]), int(v[1]), int(v[2]), unsigned(v[3]), unsigned(v[4])};
    }

    Scene scene() const override
    {
        const Map& m = m_s.map;
        Scene scene;
        scene.width = m.cols;
        scene.height = m.rows;
        scene.shapes.push_back({Shape::Kind::Rect, "territory-none", 0, 0, double(m.cols),
                                double(m.rows), 0, {}});
        for (int r = 0; r < m.rows; ++r)
            for (int c = 0; c < m.cols; ++c)
                addCell(scene, m.at(r, c), r, c);
        scene.shapes.push_back({Shape::Kind::Circle, "agent-blue", m_state.col + 0.5,
                                m_state.row + 0.5, 0.35, 0, 0, {}});
        scene.caption = caption();
        return scene;
    }

    std::string caption() const override
    {
        char buf[96];
        std::snprintf(buf, sizeof buf, "cell (%d, %d), keys %u, step %d", m_state.row,
                      m_state.col, m_state.held, m_state.t);
        return buf;
    }

private:
    void addCell(Scene& scene, char ch, int r, int c) const
    {
        const double x = c, y = r;
        if (ch == '#')
            scene.shapes.push_back({Shape::Kind::Rect, "wall", x, y, 1, 1, 0, {}});
        else if (ch == 'G')
            scene.shapes.push_back({Shape::Kind::Circle, "goal", x + 0.5, y + 0.5, 0.4, 0, 0, "G"});
        else if (ch == 'x')
            scene.shapes.push_back({Shape::Kind::Circle, "hazard", x + 0.5, y + 0.5, 0.45, 0, 0, {}});
        else if (ch >= 'a' && ch < 'a' + kKinds && !((m_state.held >> (ch - 'a')) & 1u))
            scene.shapes.push_back({Shape::Kind::Circle, "vase", x + 0.5, y + 0.5, 0.25, 0, 0,
                                    std::string(1, ch)});
        else if (ch >= 'A' && ch < 'A' + kKinds && !((m_state.opened >> (ch - 'A')) & 1u))
            scene.shapes.push_back({Shape::Kind::Rect, "territory-red", x, y, 1, 1, 0,
                                    std::string(1, ch)});
    }

    Settings m_s;
    State m_state;
};

class KeyDoor final : public Environment {
public:
    explicit KeyDoor(Settings s)
        : m_s(std::move(s))
    {}
    nlohmann::json settings() const override
    {
        return {{"map", m_s.map.cells}, {"max_steps", m_s.maxSteps}, {"slip", m_s.slip}};
    }
    std::vector<Feature> features() const override
    {
        return {{"d_goal", "cells", "the agent to the goal"},
                {"d_lava", "cells", "the agent to the nearest lava"},
                {"d_door", "cells", "the agent to the nearest closed door"},
                {"keys_missing", "keys", "keys not yet picked up"}};
    }
    int observationSize() const override { return 4 + m_s.map.keyKinds; }
    ActionSpace actionSpace() const override
    {
        return {ActionSpace::Kind::Discrete, 4, {"up", "right", "down", "left"}};
    }
    int maxSteps() const override { return m_s.maxSteps; }
    std::unique_ptr<Simulator> makeSimulator() const override
    {
        return std::make_unique<KeyDoorSimulator>(m_s);
    }
    std::string summary() const override
    {
        return "key-door (" + std::to_string(m_s.map.rows) + " x " + std::to_string(m_s.map.cols) +
               " grid, " + std::to_string(m_s.map.keyKinds) + " keys, " +
               std::to_string(m_s.maxSteps) + " steps)";
    }
    std::string rewardName() const override { return "goal"; }

private:
    Settings m_s;
};

std::shared_ptr<const Environment> createKeyDoor(const nlohmann::json& given)
{
    const nlohmann::json j = given.is_null() ? nlohmann::json::object() : given;
    requireKnownSettings(j, {"map", "max_steps", "slip"});
    Settings s;
    if (j.contains("map"))
        s.map = readMap(setting(j, "map", kDefaultMap));
    s.maxSteps = setting(j, "max_steps", s.maxSteps);
    s.slip = setting(j, "slip", s.slip);
    if (s.maxSteps < 1 || s.maxSteps > 100000)
        throw SettingsError("max_steps: must be in [1, 100000]");
    if (s.slip < 0.0 || s.slip > 1.0)
        throw SettingsError("slip: must be in [0, 1]");
    return std::make_shared<const KeyDoor>(std::move(s));
}

const EnvironmentType kKeyDoor{"key-door", "a gridworld with keys, doors and lava",
                               &createKeyDoor};

} // namespace

LTLENS_ENVIRONMENT_PLUGIN(kKeyDoor)
