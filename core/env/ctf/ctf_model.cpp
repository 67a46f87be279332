#include "ctf_model.h"

#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

namespace ltlens::env::ctf {

namespace {

constexpr int kUnreachable = -1;

double euclidean(Cell a, Cell b)
{
    const double dr = a.row - b.row;
    const double dc = a.col - b.col;
    return std::sqrt(dr * dr + dc * dc);
}

// Multi-source BFS over free cells, 4-connected, in moves; kUnreachable where no source can be
// reached (a region walled off by obstacles).
std::vector<int> bfsDistances(const Map& map, const std::vector<Cell>& sources)
{
    std::vector<int> dist(map.freeCells().size(), kUnreachable);
    std::deque<int> queue;
    for (const Cell s : sources) {
        const int k = map.cellIndex(s);
        if (dist[static_cast<size_t>(k)] == kUnreachable) {
            dist[static_cast<size_t>(k)] = 0;
            queue.push_back(k);
        }
    }
    while (!queue.empty()) {
        const int k = queue.front();
        queue.pop_front();
        const Cell c = map.freeCells()[static_cast<size_t>(k)];
        const Cell neighbours[] = {
            {c.row, c.col - 1}, {c.row - 1, c.col}, {c.row, c.col + 1}, {c.row + 1, c.col}};
        for (const Cell n : neighbours) {
            const int j = map.cellIndex(n);
            if (j < 0 || dist[static_cast<size_t>(j)] != kUnreachable)
                continue;
            dist[static_cast<size_t>(j)] = dist[static_cast<size_t>(k)] + 1;
            queue.push_back(j);
        }
    }
    return dist;
}

double nearestDistance(Cell from, const std::vector<Cell>& cells)
{
    double best = std::numeric_limits<double>::infinity();
    for (const Cell c : cells)
        best = std::min(best, euclidean(from, c));
    return best;
}

void addMass(std::vector<std::pair<int, double>>& out, int state, double probability)
{
    // Zero-mass entries would only widen the support that samplers and tests compare against.
    if (probability <= 0.0)
        return;
    for (auto& [s, p] : out) {
        if (s == state) {
            p += probability;
            return;
        }
    }
    out.emplace_back(state, probability);
}

} // namespace

const std::vector<std::string>& featureNames()
{
    static const std::vector<std::string> names{"d_ba_ra", "d_ba_rf", "d_ba_bf",
                                                "d_ba_bt", "d_ra_bf", "d_ra_rt"};
    return names;
}

const std::vector<std::string>& actionNames()
{
    static const std::vector<std::string> names{"stay", "left", "down", "right", "up"};
    return names;
}

CtfModel::CtfModel(Map map, Rules rules, std::stop_token stop)
    : m_map(std::move(map))
    , m_rules(std::move(rules))
{
    const std::string& policy = m_rules.redPolicy;
    if (policy == "fight")
        throw InputError("red policy 'fight' is not supported by the exact model");
    if (policy != "patrol" && policy != "capture" && policy != "none")
        throw InputError("unknown red policy '" + policy + "' (known: patrol, capture, none)");
    if (!(m_rules.killProbability >= 0.0 && m_rules.killProbability <= 1.0))
        throw InputError("kill probability must be in [0, 1], not " +
                         std::to_string(m_rules.killProbability));
    if (!(m_rules.redOptimalProbability >= 0.0 && m_rules.redOptimalProbability <= 1.0))
        throw InputError("red optimal probability must be in [0, 1], not " +
                         std::to_string(m_rules.redOptimalProbability));
    if (!std::isfinite(m_rules.deadRedDistance))
        throw InputError("the dead-red distance must be finite, so that robustness stays finite");
    if (m_rules.maxSteps < 1)
        throw InputError("max steps must be at least 1, not " + std::to_string(m_rules.maxSteps));

    const std::vector<Cell>& cells = m_map.freeCells();
    const int f = cellCount();
    // State indices are ints; refuse maps whose 2 F^2 states would overflow them.
    if (f > 32000)
        throw InputError(m_map.fileName() + ": " + std::to_string(f) +
                         " free cells is too many for the exact model");

    m_blueMove.resize(static_cast<size_t>(f) * kActionCount);
    for (int k = 0; k < f; ++k) {
        const Cell c = cells[static_cast<size_t>(k)];
        const Cell targets[kActionCount] = {
            c, {c.row, c.col - 1}, {c.row - 1, c.col}, {c.row, c.col + 1}, {c.row + 1, c.col}};
        for (int a = 0; a < kActionCount; ++a) {
            const int to = m_map.cellIndex(targets[a]);
            m_blueMove[static_cast<size_t>(k * kActionCount + a)] = to < 0 ? k : to;
        }
    }

    m_blueWin.resize(static_cast<size_t>(f));
    for (int k = 0; k < f; ++k)
        m_blueWin[static_cast<size_t>(k)] = m_map.inBlueTerritory(cells[static_cast<size_t>(k)])
                                                ? m_rules.killProbability
                                                : 1.0 - m_rules.killProbability;

    buildRedMoves();
    buildFeatures(stop);

    std::vector<int> blueStarts;
    std::vector<int> redStarts;
    for (int k = 0; k < f; ++k) {
        if (m_map.inBlueTerritory(cells[static_cast<size_t>(k)]))
            blueStarts.push_back(k);
        if (m_map.inRedTerritory(cells[static_cast<size_t>(k)]))
            redStarts.push_back(k);
    }
    const bool redAlive = policy != "none";
    const double p = 1.0 / static_cast<double>(blueStarts.size() * redStarts.size());
    m_initial.reserve(blueStarts.size() * redStarts.size());
    for (const int b : blueStarts)
        for (const int r : redStarts)
            m_initial.emplace_back(stateIndex({b, r, redAlive}), p);
}

void CtfModel::buildRedMoves()
{
    const int f = cellCount();
    m_redMoves.assign(static_cast<size_t>(f), {});
    if (m_rules.redPolicy == "none") {
        for (int k = 0; k < f; ++k)
            m_redMoves[static_cast<size_t>(k)] = {{k, 1.0}};
        return;
    }

    // Both heuristics head for a target set: patrol for the red border, capture for the blue
    // flag. On the target set the optimal moves are those that stay on it.
    const std::vector<Cell> targets =
        m_rules.redPolicy == "patrol" ? m_map.redBorder() : std::vector<Cell>{m_map.blueFlag()};
    const std::vector<int> dist = bfsDistances(m_map, targets);
    const auto onTarget = [&dist](int k) { return dist[static_cast<size_t>(k)] == 0; };
    const double pOptimal = m_rules.redOptimalProbability;

    for (int k = 0; k < f; ++k) {
        // Allowed moves: stay plus every free 4-neighbour, in action order. They are distinct
        // cells, so the kernel has no duplicate targets to merge.
        std::vector<int> allowed{k};
        for (int a = 1; a < kActionCount; ++a) {
            const int to = blueMove(k, a);
            if (to != k)
                allowed.push_back(to);
        }
        const int here = dist[static_cast<size_t>(k)];
        std::vector<bool> optimal(allowed.size(), false);
        size_t optimalCount = 0;
        for (size_t i = 0; i < allowed.size(); ++i) {
            const int d = dist[static_cast<size_t>(allowed[i])];
            optimal[i] = onTarget(k) ? onTarget(allowed[i])
                                     : here != kUnreachable && d != kUnreachable && d < here;
            optimalCount += optimal[i] ? 1 : 0;
        }
        const size_t otherCount = allowed.size() - optimalCount;
        std::vector<RedMove>& kernel = m_redMoves[static_cast<size_t>(k)];
        for (size_t i = 0; i < allowed.size(); ++i) {
            double p = 0.0;
            if (optimalCount == 0) // cut off from every target: wander uniformly
                p = 1.0 / static_cast<double>(allowed.size());
            else if (otherCount == 0)
                p = 1.0 / static_cast<double>(optimalCount);
            else if (optimal[i])
                p = pOptimal / static_cast<double>(optimalCount);
            else
                p = (1.0 - pOptimal) / static_cast<double>(otherCount);
            if (p > 0.0)
                kernel.push_back({allowed[i], p});
        }
    }
}

void CtfModel::buildFeatures(std::stop_token stop)
{
    const std::vector<Cell>& cells = m_map.freeCells();
    const int f = cellCount();
    std::vector<Cell> blueTerritory;
    std::vector<Cell> redTerritory;
    for (const Cell c : cells) {
        if (m_map.inBlueTerritory(c))
            blueTerritory.push_back(c);
        if (m_map.inRedTerritory(c))
            redTerritory.push_back(c);
    }
    std::vector<double> toBlueTerritory(static_cast<size_t>(f));
    std::vector<double> toRedTerritory(static_cast<size_t>(f));
    for (int k = 0; k < f; ++k) {
        toBlueTerritory[static_cast<size_t>(k)] =
            nearestDistance(cells[static_cast<size_t>(k)], blueTerritory);
        toRedTerritory[static_cast<size_t>(k)] =
            nearestDistance(cells[static_cast<size_t>(k)], redTerritory);
    }

    const size_t width = featureNames().size();
    m_features.resize(static_cast<size_t>(stateCount()) * width);
    for (int s = 0; s < stateCount(); ++s) {
        if ((s & 0xffff) == 0 && stop.stop_requested())
            throw Cancelled();
        const State st = state(s);
        const Cell blue = cells[static_cast<size_t>(st.blue)];
        const Cell red = cells[static_cast<size_t>(st.red)];
        double* row = &m_features[static_cast<size_t>(s) * width];
        row[0] = st.redAlive ? euclidean(blue, red) : m_rules.deadRedDistance;
        row[1] = euclidean(blue, m_map.redFlag());
        row[2] = euclidean(blue, m_map.blueFlag());
        row[3] = toBlueTerritory[static_cast<size_t>(st.blue)];
        row[4] = euclidean(red, m_map.blueFlag());
        row[5] = toRedTerritory[static_cast<size_t>(st.red)];
    }
}

int CtfModel::stateIndex(const State& s) const
{
    const int f = cellCount();
    return (s.redAlive ? 0 : f * f) + s.blue * f + s.red;
}

State CtfModel::state(int index) const
{
    const int f = cellCount();
    const bool alive = index < f * f;
    const int rest = alive ? index : index - f * f;
    return {rest / f, rest % f, alive};
}

std::span<const CtfModel::RedMove> CtfModel::redMoves(int cell) const
{
    return m_redMoves[static_cast<size_t>(cell)];
}

bool CtfModel::battle(int blueCell, int redCell) const
{
    const Cell b = m_map.freeCells()[static_cast<size_t>(blueCell)];
    const Cell r = m_map.freeCells()[static_cast<size_t>(redCell)];
    const int dr = b.row - r.row;
    const int dc = b.col - r.col;
    return dr * dr + dc * dc <= 1;
}

double CtfModel::blueWinProbability(int blueCell) const
{
    return m_blueWin[static_cast<size_t>(blueCell)];
}

std::optional<int> CtfModel::featureIndex(std::string_view name) const
{
    const std::vector<std::string>& names = featureNames();
    for (size_t k = 0; k < names.size(); ++k)
        if (names[k] == name)
            return static_cast<int>(k);
    return std::nullopt;
}

void CtfModel::successors(int stateIndex, int action,
                          std::vector<std::pair<int, double>>& out) const
{
    out.clear();
    const State s = state(stateIndex);
    const int blue = blueMove(s.blue, action);
    if (!s.redAlive) {
        out.emplace_back(this->stateIndex({blue, s.red, false}), 1.0);
        return;
    }
    for (const RedMove& m : redMoves(s.red)) {
        if (!battle(blue, m.to)) {
            addMass(out, this->stateIndex({blue, m.to, true}), m.probability);
            continue;
        }
        const double win = blueWinProbability(blue);
        addMass(out, this->stateIndex({blue, m.to, false}), m.probability * win);
        addMass(out, kBlueDead, m.probability * (1.0 - win));
    }
}

} // namespace ltlens::env::ctf
