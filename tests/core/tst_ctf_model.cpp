#include "env/ctf/ctf_model.h"
#include "util/errors.h"

#include <array>
#include <cmath>
#include <map>
#include <set>

#include <QtTest>

using namespace ltlens;
using namespace ltlens::env::ctf;

namespace {
const char* const kPaperBoard = LTLENS_SOURCE_DIR "/resources/maps/ctf_board_0002_obj.txt";
const char* const kTinyMap = LTLENS_SOURCE_DIR "/tests/data/ctf/tiny_4x6.txt";

Rules rulesWith(const std::string& policy)
{
    Rules r;
    r.redPolicy = policy;
    return r;
}

CtfModel paperModel(const std::string& policy = "patrol")
{
    return CtfModel(Map::load(kPaperBoard), rulesWith(policy));
}

CtfModel tinyModel(const std::string& policy = "patrol")
{
    return CtfModel(Map::load(kTinyMap), rulesWith(policy));
}

int cell(const CtfModel& m, int row, int col)
{
    const int k = m.map().cellIndex({row, col});
    if (k < 0)
        qFatal("(%d, %d) is not a free cell", row, col);
    return k;
}

int stateOf(const CtfModel& m, Cell blue, Cell red, bool alive)
{
    return m.stateIndex({cell(m, blue.row, blue.col), cell(m, red.row, red.col), alive});
}

using Kernel = std::map<std::pair<int, int>, double>;

// Red's kernel keyed by target cell, failing on a duplicate target.
Kernel kernelOf(const CtfModel& m, int row, int col)
{
    Kernel out;
    for (const auto& move : m.redMoves(cell(m, row, col))) {
        const Cell c = m.map().freeCells()[static_cast<size_t>(move.to)];
        if (!out.emplace(std::pair{c.row, c.col}, move.probability).second)
            qFatal("duplicate target in red's kernel");
    }
    return out;
}

bool sameDistribution(const Kernel& a, const Kernel& b)
{
    if (a.size() != b.size())
        return false;
    for (const auto& [key, p] : a) {
        auto it = b.find(key);
        if (it == b.end() || std::abs(it->second - p) > 1e-12)
            return false;
    }
    return true;
}

QString describe(const Kernel& k)
{
    QStringList parts;
    for (const auto& [c, p] : k)
        parts << QStringLiteral("(%1,%2):%3").arg(c.first).arg(c.second).arg(p);
    return parts.join(' ');
}

std::map<int, double> successorsOf(const CtfModel& m, int state, int action)
{
    std::vector<std::pair<int, double>> out;
    m.successors(state, action, out);
    std::map<int, double> byState;
    for (const auto& [s, p] : out)
        if (!byState.emplace(s, p).second)
            qFatal("successors() returned a duplicate successor");
    return byState;
}

bool sameSuccessors(const std::map<int, double>& a, const std::map<int, double>& b)
{
    if (a.size() != b.size())
        return false;
    for (const auto& [s, p] : a) {
        auto it = b.find(s);
        if (it == b.end() || std::abs(it->second - p) > 1e-12)
            return false;
    }
    return true;
}

struct Episode {
    double mean = 0.0;
    double standardError = 0.0;
};

// Forward propagation of the state distribution under the uniform random policy: the mass that
// first puts blue on the red flag collects reward 1 and leaves; blue's death leaves with 0.
double exactReturn(const CtfModel& m, int horizon)
{
    const int redFlag = m.map().cellIndex(m.map().redFlag());
    std::vector<double> now(static_cast<size_t>(m.stateCount()), 0.0);
    for (const auto& [s, p] : m.initialDistribution())
        now[static_cast<size_t>(s)] += p;
    std::vector<std::pair<int, double>> out;
    double value = 0.0;
    for (int t = 0; t < horizon; ++t) {
        std::vector<double> next(now.size(), 0.0);
        for (int s = 0; s < m.stateCount(); ++s) {
            const double mass = now[static_cast<size_t>(s)];
            if (mass == 0.0)
                continue;
            for (int a = 0; a < kActionCount; ++a) {
                m.successors(s, a, out);
                for (const auto& [to, p] : out) {
                    if (to == CtfModel::kBlueDead)
                        continue;
                    const double q = mass * p / kActionCount;
                    if (m.state(to).blue == redFlag)
                        value += q;
                    else
                        next[static_cast<size_t>(to)] += q;
                }
            }
        }
        now.swap(next);
    }
    return value;
}

Episode monteCarloReturn(const CtfModel& m, int horizon, int episodes, std::uint64_t seed)
{
    const int redFlag = m.map().cellIndex(m.map().redFlag());
    const CtfSimulator sim(m);
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> action(0, kActionCount - 1);
    double sum = 0.0;
    double sumSquares = 0.0;
    for (int e = 0; e < episodes; ++e) {
        State s = sim.reset(rng);
        double reward = 0.0;
        for (int t = 0; t < horizon; ++t) {
            const CtfSimulator::Step step = sim.step(s, action(rng), rng);
            if (step.blueDead)
                break;
            s = step.next;
            if (s.blue == redFlag) {
                reward = 1.0;
                break;
            }
        }
        sum += reward;
        sumSquares += reward * reward;
    }
    const double n = episodes;
    const double mean = sum / n;
    const double variance = (sumSquares - n * mean * mean) / (n - 1.0);
    return {mean, std::sqrt(std::max(variance, 0.0) / n)};
}
} // namespace

Q_DECLARE_METATYPE(Kernel)

class TestCtfModel : public QObject {
    Q_OBJECT
private slots:
    void stateIndexing()
    {
        const CtfModel m = paperModel();
        QCOMPARE(m.cellCount(), 96);
        QCOMPARE(m.stateCount(), 2 * 96 * 96);
        for (int s = 0; s < m.stateCount(); ++s)
            QCOMPARE(m.stateIndex(m.state(s)), s);
        QCOMPARE(m.stateIndex({2, 5, true}), 2 * 96 + 5);
        QCOMPARE(m.stateIndex({2, 5, false}), 96 * 96 + 2 * 96 + 5);
        QVERIFY(m.state(96 * 96 + 7) == (State{0, 7, false}));
        QCOMPARE(m.rules().maxSteps, 200);
    }

    void blueMoves()
    {
        const CtfModel m = paperModel();
        const int corner = cell(m, 0, 0);
        QCOMPARE(m.blueMove(corner, Stay), corner);
        QCOMPARE(m.blueMove(corner, Left), corner); // wall
        QCOMPARE(m.blueMove(corner, Down), corner); // wall (row - 1)
        QCOMPARE(m.blueMove(corner, Right), cell(m, 0, 1));
        QCOMPARE(m.blueMove(corner, Up), cell(m, 1, 0));
        const int far = cell(m, 9, 9);
        QCOMPARE(m.blueMove(far, Right), far);
        QCOMPARE(m.blueMove(far, Up), far);
        QCOMPARE(m.blueMove(far, Left), cell(m, 9, 8));
        QCOMPARE(m.blueMove(far, Down), cell(m, 8, 9));
        // Obstacles (4,4) (4,5) (5,4) (5,5) block from every side.
        QCOMPARE(m.blueMove(cell(m, 4, 3), Right), cell(m, 4, 3));
        QCOMPARE(m.blueMove(cell(m, 4, 3), Left), cell(m, 4, 2));
        QCOMPARE(m.blueMove(cell(m, 3, 4), Up), cell(m, 3, 4));
        QCOMPARE(m.blueMove(cell(m, 6, 5), Down), cell(m, 6, 5));
        QCOMPARE(m.blueMove(cell(m, 5, 6), Left), cell(m, 5, 6));
        QCOMPARE(m.blueMove(cell(m, 5, 6), Right), cell(m, 5, 7));
    }

    void redKernelsAreDistributions_data()
    {
        QTest::addColumn<QString>("map");
        QTest::addColumn<QString>("policy");
        for (const char* policy : {"patrol", "capture", "none"}) {
            QTest::addRow("paper %s", policy) << kPaperBoard << policy;
            QTest::addRow("tiny %s", policy) << kTinyMap << policy;
        }
    }

    void redKernelsAreDistributions()
    {
        QFETCH(QString, map);
        QFETCH(QString, policy);
        const CtfModel m(Map::load(map.toStdString()), rulesWith(policy.toStdString()));
        for (int k = 0; k < m.cellCount(); ++k) {
            std::set<int> legal{k};
            for (int a = 0; a < kActionCount; ++a)
                legal.insert(m.blueMove(k, a));
            std::set<int> seen;
            double sum = 0.0;
            for (const auto& move : m.redMoves(k)) {
                QVERIFY(move.probability > 0.0);
                QVERIFY(legal.count(move.to) == 1);
                QVERIFY2(seen.insert(move.to).second, "duplicate target");
                sum += move.probability;
            }
            QVERIFY(std::abs(sum - 1.0) < 1e-12);
        }
    }

    void patrolKernelsByHand_data()
    {
        QTest::addColumn<int>("row");
        QTest::addColumn<int>("col");
        QTest::addColumn<Kernel>("expected");
        const double o = 0.25 / 3; // the rest over three non-optimal moves
        // On the border: the optimal moves are the border cells among stay/left/right/up.
        QTest::newRow("border (0,4)")
            << 0 << 4 << Kernel{{{0, 4}, 0.375}, {{1, 4}, 0.375}, {{0, 3}, 0.125}, {{0, 5}, 0.125}};
        QTest::newRow("border next to an obstacle (4,3)")
            << 4 << 3 << Kernel{{{4, 3}, 0.375}, {{5, 3}, 0.375}, {{4, 2}, 0.125}, {{3, 3}, 0.125}};
        // Two steps from (0,4): only (0,3) shortens the path.
        QTest::newRow("two steps (0,2)")
            << 0 << 2 << Kernel{{{0, 3}, 0.75}, {{0, 2}, o}, {{0, 1}, o}, {{1, 2}, o}};
        // One step from two border cells: both are optimal.
        QTest::newRow("two nearest (3,3)")
            << 3 << 3
            << Kernel{{{3, 4}, 0.375}, {{4, 3}, 0.375}, {{3, 3}, o}, {{3, 2}, o}, {{2, 3}, o}};
        // The red flag is 3 steps from both (5,3) and (6,4): two shortest-path next cells.
        QTest::newRow("red flag (6,1)")
            << 6 << 1
            << Kernel{{{5, 1}, 0.375}, {{6, 2}, 0.375}, {{6, 1}, o}, {{6, 0}, o}, {{7, 1}, o}};
        // A corner: blocked moves add nothing to staying (no duplicate targets).
        QTest::newRow("corner (9,0)")
            << 9 << 0 << Kernel{{{9, 1}, 0.75}, {{9, 0}, 0.125}, {{8, 0}, 0.125}};
        // Red deep in blue territory heads back to its border.
        QTest::newRow("blue corner (0,9)")
            << 0 << 9 << Kernel{{{0, 8}, 0.75}, {{0, 9}, 0.125}, {{1, 9}, 0.125}};
    }

    void patrolKernelsByHand()
    {
        QFETCH(int, row);
        QFETCH(int, col);
        QFETCH(Kernel, expected);
        const CtfModel m = paperModel();
        const Kernel actual = kernelOf(m, row, col);
        QVERIFY2(sameDistribution(actual, expected), qPrintable(describe(actual)));
    }

    void otherRedPolicies()
    {
        const CtfModel capture = paperModel("capture");
        QVERIFY(sameDistribution(kernelOf(capture, 4, 8), Kernel{{{4, 9}, 0.75},
                                                                 {{4, 8}, 0.0625},
                                                                 {{4, 7}, 0.0625},
                                                                 {{3, 8}, 0.0625},
                                                                 {{5, 8}, 0.0625}}));
        // On the blue flag the only optimal move is to stay on it.
        QVERIFY(sameDistribution(
            kernelOf(capture, 4, 9),
            Kernel{{{4, 9}, 0.75}, {{4, 8}, 0.25 / 3}, {{3, 9}, 0.25 / 3}, {{5, 9}, 0.25 / 3}}));
        // Two shortest-path next cells, (3,9) and (4,8), share the optimal mass.
        QVERIFY(sameDistribution(kernelOf(capture, 3, 8), Kernel{{{3, 9}, 0.375},
                                                                 {{4, 8}, 0.375},
                                                                 {{3, 8}, 0.25 / 3},
                                                                 {{3, 7}, 0.25 / 3},
                                                                 {{2, 8}, 0.25 / 3}}));
        // Around the obstacle block from (4,3), over the top (8 steps) beats below (10).
        QVERIFY(sameDistribution(
            kernelOf(capture, 4, 3),
            Kernel{{{3, 3}, 0.75}, {{4, 3}, 0.25 / 3}, {{4, 2}, 0.25 / 3}, {{5, 3}, 0.25 / 3}}));

        const CtfModel none = paperModel("none");
        QVERIFY(sameDistribution(kernelOf(none, 0, 2), Kernel{{{0, 2}, 1.0}}));
        for (const auto& [s, p] : none.initialDistribution())
            QVERIFY(!none.state(s).redAlive);

        // Zero-probability moves are left out of the kernel.
        Rules greedy;
        greedy.redOptimalProbability = 1.0;
        const CtfModel g(Map::load(kPaperBoard), greedy);
        QVERIFY(sameDistribution(kernelOf(g, 0, 2), Kernel{{{0, 3}, 1.0}}));
        Rules contrary;
        contrary.redOptimalProbability = 0.0;
        const CtfModel c(Map::load(kPaperBoard), contrary);
        QVERIFY(sameDistribution(kernelOf(c, 0, 2),
                                 Kernel{{{0, 2}, 1.0 / 3}, {{0, 1}, 1.0 / 3}, {{1, 2}, 1.0 / 3}}));
    }

    void ruleErrors_data()
    {
        QTest::addColumn<QString>("policy");
        QTest::addColumn<double>("kill");
        QTest::addColumn<QString>("message");
        QTest::newRow("unknown") << "chase" << 0.75
                                 << "unknown red policy 'chase' (known: patrol, capture, none)";
        QTest::newRow("fight") << "fight" << 0.75
                               << "red policy 'fight' is not supported by the exact model";
        QTest::newRow("kill probability")
            << "patrol" << 1.5 << "kill probability must be in [0, 1], not 1.500000";
    }

    void ruleErrors()
    {
        QFETCH(QString, policy);
        QFETCH(double, kill);
        QFETCH(QString, message);
        Rules rules = rulesWith(policy.toStdString());
        rules.killProbability = kill;
        try {
            const CtfModel model(Map::load(kPaperBoard), rules);
            Q_UNUSED(model);
            QFAIL("expected an InputError");
        } catch (const InputError& e) {
            QCOMPARE(QString(e.what()), message);
        }
    }

    void battleRange()
    {
        const CtfModel m = paperModel();
        QVERIFY(m.battle(cell(m, 2, 5), cell(m, 2, 5)));
        QVERIFY(m.battle(cell(m, 2, 5), cell(m, 2, 4)));
        QVERIFY(m.battle(cell(m, 2, 5), cell(m, 3, 5)));
        QVERIFY(!m.battle(cell(m, 2, 5), cell(m, 3, 4))); // diagonal: sqrt(2) > 1
        QVERIFY(!m.battle(cell(m, 2, 5), cell(m, 2, 3)));
        QCOMPARE(m.blueWinProbability(cell(m, 2, 5)), 0.75);
        QCOMPARE(m.blueWinProbability(cell(m, 4, 9)), 0.75); // the blue flag is blue territory
        QCOMPARE(m.blueWinProbability(cell(m, 2, 4)), 0.25);
        const CtfModel tiny = tinyModel();
        QCOMPARE(tiny.blueWinProbability(cell(tiny, 1, 4)), 0.25); // a start marker
    }

    void successorsAreDistributions_data()
    {
        QTest::addColumn<QString>("map");
        QTest::addColumn<QString>("policy");
        QTest::newRow("paper patrol") << kPaperBoard << "patrol";
        QTest::newRow("tiny patrol") << kTinyMap << "patrol";
        QTest::newRow("tiny capture") << kTinyMap << "capture";
        QTest::newRow("tiny none") << kTinyMap << "none";
    }

    void successorsAreDistributions()
    {
        QFETCH(QString, map);
        QFETCH(QString, policy);
        const CtfModel m(Map::load(map.toStdString()), rulesWith(policy.toStdString()));
        std::vector<std::pair<int, double>> out;
        std::vector<int> seenAt(static_cast<size_t>(m.stateCount()) + 1, -1);
        int call = 0;
        for (int s = 0; s < m.stateCount(); ++s) {
            for (int a = 0; a < kActionCount; ++a, ++call) {
                out.assign(3, {0, 0.5}); // successors() must clear it
                m.successors(s, a, out);
                double sum = 0.0;
                for (const auto& [to, p] : out) {
                    QVERIFY(to == CtfModel::kBlueDead || (to >= 0 && to < m.stateCount()));
                    QVERIFY(p > 0.0);
                    int& seen = seenAt[static_cast<size_t>(to + 1)];
                    QVERIFY2(seen != call, "duplicate successor");
                    seen = call;
                    sum += p;
                }
                if (std::abs(sum - 1.0) > 1e-12)
                    QFAIL(qPrintable(QStringLiteral("state %1 action %2 sums to %3")
                                         .arg(s)
                                         .arg(a)
                                         .arg(sum, 0, 'g', 17)));
            }
        }
    }

    void battleInBlueTerritory()
    {
        const CtfModel m = paperModel();
        // Red (2,4) is on its border: (2,4) (1,4) (3,4) get 0.25 each, (2,3) (2,5) 0.125 each.
        // Blue steps left onto (2,5), blue territory, and fights red at (2,4) and at (2,5).
        const std::map<int, double> expected{
            {stateOf(m, {2, 5}, {2, 4}, false), 0.25 * 0.75},
            {stateOf(m, {2, 5}, {2, 5}, false), 0.125 * 0.75},
            {CtfModel::kBlueDead, (0.25 + 0.125) * 0.25}, // merged over both battles
            {stateOf(m, {2, 5}, {1, 4}, true), 0.25},
            {stateOf(m, {2, 5}, {3, 4}, true), 0.25},
            {stateOf(m, {2, 5}, {2, 3}, true), 0.125},
        };
        QVERIFY(sameSuccessors(successorsOf(m, stateOf(m, {2, 6}, {2, 4}, true), Left), expected));

        const std::map<int, double> staying{
            {stateOf(m, {2, 6}, {2, 5}, false), 0.125 * 0.75},
            {CtfModel::kBlueDead, 0.125 * 0.25},
            {stateOf(m, {2, 6}, {2, 4}, true), 0.25},
            {stateOf(m, {2, 6}, {1, 4}, true), 0.25},
            {stateOf(m, {2, 6}, {3, 4}, true), 0.25},
            {stateOf(m, {2, 6}, {2, 3}, true), 0.125},
        };
        QVERIFY(sameSuccessors(successorsOf(m, stateOf(m, {2, 6}, {2, 4}, true), Stay), staying));
    }

    void battleInRedTerritory()
    {
        const CtfModel m = paperModel();
        // Red (0,0) moves to (0,1) with 0.75 and meets blue at (0,2), in red territory.
        const std::map<int, double> expected{
            {stateOf(m, {0, 2}, {0, 1}, false), 0.75 * 0.25},
            {CtfModel::kBlueDead, 0.75 * 0.75},
            {stateOf(m, {0, 2}, {0, 0}, true), 0.125},
            {stateOf(m, {0, 2}, {1, 0}, true), 0.125},
        };
        QVERIFY(sameSuccessors(successorsOf(m, stateOf(m, {0, 2}, {0, 0}, true), Stay), expected));
    }

    void deadRedNeitherMovesNorFights()
    {
        const CtfModel m = paperModel();
        const std::map<int, double> expected{{stateOf(m, {0, 1}, {0, 1}, false), 1.0}};
        QVERIFY(
            sameSuccessors(successorsOf(m, stateOf(m, {0, 0}, {0, 1}, false), Right), expected));
    }

    void features()
    {
        const CtfModel m = paperModel();
        QCOMPARE(featureNames(), (std::vector<std::string>{"d_ba_ra", "d_ba_rf", "d_ba_bf",
                                                           "d_ba_bt", "d_ra_bf", "d_ra_rt"}));
        QCOMPARE(m.featureIndex("d_ba_bt"), std::optional<int>(3));
        QCOMPARE(m.featureIndex("d_ra_rt"), std::optional<int>(5));
        QCOMPARE(m.featureIndex("nope"), std::optional<int>());

        const auto values = [&m](int s) {
            std::vector<double> v;
            for (int k = 0; k < 6; ++k)
                v.push_back(m.feature(s, k));
            return v;
        };
        // Blue (0,0) in red territory, red on its flag (6,1).
        const std::vector<double> a{
            std::sqrt(37.0), std::sqrt(37.0), std::sqrt(97.0), 5.0, std::sqrt(68.0), 0.0};
        QCOMPARE(values(stateOf(m, {0, 0}, {6, 1}, true)), a);
        std::vector<double> aDead = a;
        aDead[0] = 100.0;
        QCOMPARE(values(stateOf(m, {0, 0}, {6, 1}, false)), aDead);
        // Obstacles are no territory: from (4,3) the nearest blue cell is (3,5), and from (4,6)
        // the nearest red cell is (3,4).
        const std::vector<double> b{3.0, std::sqrt(8.0), 6.0, std::sqrt(5.0), 3.0, std::sqrt(5.0)};
        QCOMPARE(values(stateOf(m, {4, 3}, {4, 6}, true)), b);
        // Same cell.
        QCOMPARE(m.feature(stateOf(m, {4, 9}, {4, 9}, true), 0), 0.0);
        QCOMPARE(m.feature(stateOf(m, {4, 9}, {4, 9}, true), 2), 0.0);
        QCOMPARE(m.feature(stateOf(m, {4, 9}, {4, 9}, true), 4), 0.0);

        Rules rules;
        rules.deadRedDistance = 42.0;
        const CtfModel custom(Map::load(kPaperBoard), rules);
        QCOMPARE(custom.feature(stateOf(custom, {0, 0}, {6, 1}, false), 0), 42.0);

        // Start markers lie outside both territories.
        const CtfModel tiny = tinyModel();
        const int s = stateOf(tiny, {1, 4}, {0, 2}, true);
        QCOMPARE(tiny.feature(s, 3), 1.0);
        QCOMPARE(tiny.feature(s, 5), 1.0);
    }

    void initialDistribution()
    {
        const CtfModel m = paperModel();
        const auto& initial = m.initialDistribution();
        QCOMPARE(initial.size(), size_t(48 * 48));
        std::set<int> seen;
        double sum = 0.0;
        for (const auto& [s, p] : initial) {
            const State st = m.state(s);
            QVERIFY(st.redAlive);
            QVERIFY(m.map().inBlueTerritory(m.map().freeCells()[static_cast<size_t>(st.blue)]));
            QVERIFY(m.map().inRedTerritory(m.map().freeCells()[static_cast<size_t>(st.red)]));
            QVERIFY(seen.insert(s).second);
            QCOMPARE(p, 1.0 / (48 * 48));
            sum += p;
        }
        QVERIFY(std::abs(sum - 1.0) < 1e-12);
        QCOMPARE(tinyModel().initialDistribution().size(), size_t(10 * 9));
    }

    void simulatorResetMatchesInitialDistribution()
    {
        const CtfModel m = paperModel();
        const CtfSimulator sim(m);
        std::set<int> support;
        for (const auto& [s, p] : m.initialDistribution())
            support.insert(s);
        std::mt19937_64 rng(7);
        const int n = 20000;
        int redOnFlag = 0;
        const int redFlag = m.map().cellIndex(m.map().redFlag());
        for (int k = 0; k < n; ++k) {
            const State s = sim.reset(rng);
            QVERIFY(support.count(m.stateIndex(s)) == 1);
            redOnFlag += s.red == redFlag ? 1 : 0;
        }
        const double p = 1.0 / 48;
        QVERIFY(std::abs(redOnFlag / double(n) - p) <= 5 * std::sqrt(p * (1 - p) / n));
    }

    void simulatorTransitionsMatchModel_data()
    {
        QTest::addColumn<QString>("map");
        QTest::addColumn<QString>("policy");
        QTest::addColumn<int>("blueRow");
        QTest::addColumn<int>("blueCol");
        QTest::addColumn<int>("redRow");
        QTest::addColumn<int>("redCol");
        QTest::addColumn<bool>("alive");
        QTest::addColumn<int>("action");
        const QString paper = kPaperBoard;
        const QString tiny = kTinyMap;
        QTest::newRow("battles in blue territory")
            << paper << "patrol" << 2 << 6 << 2 << 4 << true << int(Left);
        QTest::newRow("one battle, blue stays")
            << paper << "patrol" << 2 << 6 << 2 << 4 << true << int(Stay);
        QTest::newRow("battle in red territory")
            << paper << "patrol" << 0 << 2 << 0 << 0 << true << int(Stay);
        QTest::newRow("blue blocked by an obstacle")
            << paper << "patrol" << 4 << 3 << 3 << 3 << true << int(Right);
        QTest::newRow("dead red") << paper << "patrol" << 0 << 0 << 0 << 1 << false << int(Right);
        QTest::newRow("blue onto the red flag")
            << paper << "patrol" << 6 << 2 << 6 << 1 << true << int(Left);
        QTest::newRow("no battle") << paper << "patrol" << 5 << 6 << 9 << 0 << true << int(Up);
        QTest::newRow("capture next to the flag")
            << paper << "capture" << 4 << 8 << 4 << 7 << true << int(Right);
        QTest::newRow("battle on a start marker")
            << tiny << "patrol" << 1 << 4 << 1 << 5 << true << int(Stay);
        QTest::newRow("tiny, red on its border")
            << tiny << "patrol" << 3 << 3 << 3 << 2 << true << int(Left);
    }

    void simulatorTransitionsMatchModel()
    {
        QFETCH(QString, map);
        QFETCH(QString, policy);
        QFETCH(int, blueRow);
        QFETCH(int, blueCol);
        QFETCH(int, redRow);
        QFETCH(int, redCol);
        QFETCH(bool, alive);
        QFETCH(int, action);
        const CtfModel m(Map::load(map.toStdString()), rulesWith(policy.toStdString()));
        const CtfSimulator sim(m);
        const int s = stateOf(m, {blueRow, blueCol}, {redRow, redCol}, alive);
        const std::map<int, double> exact = successorsOf(m, s, action);

        const int n = 20000;
        std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(s) * 5 +
                            static_cast<std::uint64_t>(action));
        std::map<int, int> counts;
        for (int k = 0; k < n; ++k) {
            const CtfSimulator::Step step = sim.step(m.state(s), action, rng);
            const int to = step.blueDead ? CtfModel::kBlueDead : m.stateIndex(step.next);
            QVERIFY2(exact.count(to) == 1, "sampled a successor outside the exact support");
            ++counts[to];
        }
        for (const auto& [to, p] : exact) {
            const double frequency = counts[to] / double(n);
            const double se = std::sqrt(p * (1.0 - p) / n);
            QVERIFY2(std::abs(frequency - p) <= 5.0 * se + 1e-12,
                     qPrintable(QStringLiteral("successor %1: frequency %2, exact %3")
                                    .arg(to)
                                    .arg(frequency)
                                    .arg(p)));
        }
    }

    void simulatorReturnsMatchModel_data()
    {
        QTest::addColumn<QString>("map");
        QTest::addColumn<QString>("policy");
        QTest::newRow("paper patrol") << QString(kPaperBoard) << "patrol";
        QTest::newRow("paper capture") << QString(kPaperBoard) << "capture";
        QTest::newRow("tiny patrol") << QString(kTinyMap) << "patrol";
    }

    // Uniform random blue, +1 on first reaching the red flag, episodes of at most 50 steps.
    void simulatorReturnsMatchModel()
    {
        QFETCH(QString, map);
        QFETCH(QString, policy);
        const CtfModel m(Map::load(map.toStdString()), rulesWith(policy.toStdString()));
        const double exact = exactReturn(m, 50);
        const Episode mc = monteCarloReturn(m, 50, 20000, 20240601);
        qInfo("exact %.6f mc %.6f se %.6f", exact, mc.mean, mc.standardError);
        QVERIFY(exact > 0.0);
        QVERIFY2(std::abs(mc.mean - exact) <= 4.0 * mc.standardError,
                 qPrintable(QStringLiteral("exact %1, Monte-Carlo %2 +- %3")
                                .arg(exact)
                                .arg(mc.mean)
                                .arg(mc.standardError)));
    }

    void observation()
    {
        const CtfModel m = paperModel();
        std::array<float, kObservationSize> out{};
        encodeObservation(m, m.state(stateOf(m, {4, 9}, {6, 1}, true)), out);
        QCOMPARE(out, (std::array<float, 5>{4.0F / 9, 1.0F, 6.0F / 9, 1.0F / 9, 1.0F}));
        encodeObservation(m, m.state(stateOf(m, {0, 0}, {9, 9}, false)), out);
        QCOMPARE(out, (std::array<float, 5>{0.0F, 0.0F, 1.0F, 1.0F, 0.0F}));

        const CtfModel tiny = tinyModel();
        encodeObservation(tiny, tiny.state(stateOf(tiny, {1, 4}, {3, 0}, true)), out);
        QCOMPARE(out, (std::array<float, 5>{1.0F / 3, 4.0F / 5, 1.0F, 0.0F, 1.0F}));

        std::array<float, 4> small{};
        QVERIFY_THROWS_EXCEPTION(std::invalid_argument, encodeObservation(m, m.state(0), small));
    }
};

QTEST_APPLESS_MAIN(TestCtfModel)
#include "tst_ctf_model.moc"
