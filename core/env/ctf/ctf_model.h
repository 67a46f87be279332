#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <span>
#include <stop_token>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ltlens::env::ctf {

// Cell codes of the reference map format (whitespace-separated integers, one row per line).
enum class CellCode : int {
    BlueBackground = 0,
    RedBackground = 1,
    BlueUgv = 2, // start markers: belong to neither territory
    BlueUav = 3,
    RedUgv = 4,
    RedUav = 5,
    BlueFlag = 6,
    RedFlag = 7,
    Obstacle = 8,
};

struct Cell {
    int row = 0;
    int col = 0;
    friend bool operator==(const Cell&, const Cell&) = default;
};

// A validated capture-the-flag map: rectangular, even width, exactly one flag of each colour,
// known codes. Blue territory = code 0 plus the blue flag; red territory = code 1 plus the red
// flag. Cells outside the grid are walls.
class Map {
public:
    // Errors are InputError naming file, line and column ("board.txt:3:7: unknown cell code 9").
    static Map load(const std::filesystem::path& file);
    static Map parse(const std::string& text, const std::string& fileName);

    int rows() const { return m_rows; }
    int cols() const { return m_cols; }
    const std::string& fileName() const { return m_fileName; }
    CellCode code(Cell c) const;
    bool inside(Cell c) const
    {
        return c.row >= 0 && c.row < m_rows && c.col >= 0 && c.col < m_cols;
    }
    bool isFree(Cell c) const; // inside and not an obstacle
    bool inBlueTerritory(Cell c) const;
    bool inRedTerritory(Cell c) const;
    Cell blueFlag() const { return m_blueFlag; }
    Cell redFlag() const { return m_redFlag; }

    // Free cells in row-major order; their position in this list is the cell index.
    const std::vector<Cell>& freeCells() const { return m_free; }
    int cellIndex(Cell c) const; // -1 when not free
    // Red cells with a 4-neighbour in blue territory or on an obstacle (row-major), and the same
    // for blue.
    const std::vector<Cell>& redBorder() const { return m_redBorder; }
    const std::vector<Cell>& blueBorder() const { return m_blueBorder; }

private:
    int m_rows = 0;
    int m_cols = 0;
    std::string m_fileName;
    std::vector<CellCode> m_codes; // row-major
    std::vector<Cell> m_free;
    std::vector<int> m_index; // row-major, -1 for obstacles
    std::vector<Cell> m_redBorder;
    std::vector<Cell> m_blueBorder;
    Cell m_blueFlag;
    Cell m_redFlag;
};

// Actions of the reference code: 0 stay, 1 left (col - 1), 2 down (row - 1), 3 right (col + 1),
// 4 up (row + 1). Moves into walls or obstacles leave the agent where it is.
enum Action : int { Stay = 0, Left = 1, Down = 2, Right = 3, Up = 4 };
inline constexpr int kActionCount = 5;
// "stay", "left", "down", "right", "up": the actions' names in Action order.
const std::vector<std::string>& actionNames();

struct Rules {
    int maxSteps = 200;
    double killProbability = 0.75;       // P(the agent standing in its own territory wins a battle)
    std::string redPolicy = "patrol";    // patrol | capture | none
    double redOptimalProbability = 0.75; // mass on the heuristic's optimal next cells
    double deadRedDistance = 100.0;      // d_ba_ra once red is dead (the reference uses +inf)
};

// Features: d_ba_ra, d_ba_rf, d_ba_bf, d_ba_bt, d_ra_bf, d_ra_rt (Euclidean, in cells).
const std::vector<std::string>& featureNames();

struct State {
    int blue = 0; // cell indices into Map::freeCells()
    int red = 0;
    bool redAlive = true;
    friend bool operator==(const State&, const State&) = default;
};

// The exact model: every (blue cell, red cell, red alive) state and its transition
// probabilities in factored form. Step order: red moves (if alive), then blue moves, then a
// battle is fought when the two are within distance 1 (same or 4-adjacent cell) and red is
// alive: blue wins with blueWinProbability(blue's new cell) and red dies (and stops for good);
// otherwise blue dies, which ends the episode with no reward (kBlueDead).
class CtfModel {
public:
    static constexpr int kBlueDead = -1;

    // InputError for an unknown red policy; Cancelled when `stop` is requested while the
    // per-state features are computed (seconds on a large map).
    CtfModel(Map map, Rules rules, std::stop_token stop = {});
    const Map& map() const { return m_map; }
    const Rules& rules() const { return m_rules; }

    int cellCount() const { return static_cast<int>(m_map.freeCells().size()); }
    // index = (alive ? 0 : F*F) + blue * F + red, F = cellCount()
    int stateCount() const { return 2 * cellCount() * cellCount(); }
    int stateIndex(const State& s) const;
    State state(int index) const;

    // Factored structure shared by every candidate.
    int blueMove(int cell, int action) const
    {
        return m_blueMove[static_cast<size_t>(cell * kActionCount + action)];
    }
    struct RedMove {
        int to;
        double probability;
    };
    std::span<const RedMove> redMoves(int cell) const; // red's kernel from `cell` (when alive)
    bool battle(int blueCell, int redCell) const;      // Euclidean distance <= 1
    double blueWinProbability(int blueCell) const;     // kill p in blue territory, 1 - p elsewhere

    // Feature values of a state, in featureNames() order.
    double feature(int stateIndex, int featureIndex) const
    {
        return m_features[static_cast<size_t>(stateIndex) * featureNames().size() +
                          static_cast<size_t>(featureIndex)];
    }
    std::optional<int> featureIndex(std::string_view name) const;

    // Uniform over blue in blue territory x red in red territory, red alive.
    const std::vector<std::pair<int, double>>& initialDistribution() const { return m_initial; }

    // The full successor distribution of (state, action): (next state or kBlueDead, probability),
    // probabilities summing to 1. For tests and generic algorithms; the learners use the
    // factored accessors above.
    void successors(int stateIndex, int action, std::vector<std::pair<int, double>>& out) const;

private:
    void buildRedMoves();
    void buildFeatures(std::stop_token stop);

    Map m_map;
    Rules m_rules;
    std::vector<int> m_blueMove;
    std::vector<double> m_blueWin; // per cell: P(blue wins a battle fought there)
    std::vector<std::vector<RedMove>> m_redMoves;
    std::vector<double> m_features;
    std::vector<std::pair<int, double>> m_initial;
};

// Monte-Carlo simulator with the same rules, for agreement tests and for learners that sample.
class CtfSimulator {
public:
    explicit CtfSimulator(const CtfModel& model)
        : m_model(model)
    {}
    State reset(std::mt19937_64& rng) const;
    struct Step {
        State next;
        bool blueDead = false;
    };
    Step step(const State& s, int action, std::mt19937_64& rng) const;

private:
    const CtfModel& m_model;
};

// Observation for neural policies (docs/environments/ctf.md): 5 floats
// [blue row / (rows-1), blue col / (cols-1), red row / (rows-1), red col / (cols-1), red alive].
inline constexpr int kObservationSize = 5;
void encodeObservation(const CtfModel& model, const State& s, std::span<float> out);

} // namespace ltlens::env::ctf
