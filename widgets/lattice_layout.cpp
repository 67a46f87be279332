#include "lattice_layout.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace ltlens::widgets {

namespace {

constexpr double kBlockGapX = 2.0;
constexpr double kBlockGapY = 1.2;

using logic::Explanation;
using logic::Part;

std::uint32_t partMask(const Explanation& e, Part p)
{
    std::uint32_t mask = 0;
    for (int i = 0; i < e.predicateCount(); ++i)
        if (e.used(i) && e.part(i) == p)
            mask |= 1U << i;
    return mask;
}

// Orders structures: single clause before two, CNF before DNF, then the second clause's members.
std::uint64_t structureSignature(const Explanation& e, Part p)
{
    std::uint32_t second = 0;
    for (int i = 0; i < e.predicateCount(); ++i)
        if (e.used(i) && e.part(i) == p && e.clause(i) == 1)
            second |= 1U << i;
    const std::uint64_t twoClauses = second != 0 ? 1 : 0;
    const std::uint64_t form = e.form(p) == logic::NormalForm::Dnf ? 1 : 0;
    return twoClauses << 40 | form << 32 | second;
}

// Negations of the F predicates (high bits) then of the G predicates, in predicate order.
int negationColumn(const Explanation& e, std::uint32_t fMask, std::uint32_t gMask)
{
    int column = 0;
    for (std::uint32_t mask : {fMask, gMask})
        for (int i = 0; i < e.predicateCount(); ++i)
            if (mask & (1U << i))
                column = column << 1 | (e.negated(i) ? 1 : 0);
    return column;
}

std::vector<int> members(std::uint32_t mask)
{
    std::vector<int> out;
    for (int i = 0; i < 32; ++i)
        if (mask & (1U << i))
            out.push_back(i);
    return out;
}

QString setLabel(std::uint32_t mask, const std::vector<std::string>& names)
{
    QString s = QStringLiteral("{");
    bool first = true;
    for (int i : members(mask)) {
        if (!first)
            s += QStringLiteral(", ");
        s += displayName(names[static_cast<size_t>(i)]);
        first = false;
    }
    return s + QStringLiteral("}");
}

struct BlockBuild {
    LatticeBlock block;
    std::set<std::uint64_t> fSignatures;
    std::set<std::uint64_t> gSignatures;
};

struct Placement {
    int block;
    std::uint64_t fSignature;
    std::uint64_t gSignature;
    int column;
};

// Rows of blocks, each row holding blocks of one F/G size only.
std::vector<std::vector<int>> packRows(const std::vector<LatticeBlock>& blocks, int perRow)
{
    std::vector<std::vector<int>> rows;
    for (int b = 0; b < static_cast<int>(blocks.size()); ++b) {
        const auto& block = blocks[static_cast<size_t>(b)];
        const bool sameGroup =
            !rows.empty() &&
            std::popcount(blocks[static_cast<size_t>(rows.back().front())].fMask) ==
                std::popcount(block.fMask) &&
            std::popcount(blocks[static_cast<size_t>(rows.back().front())].gMask) ==
                std::popcount(block.gMask);
        if (sameGroup && static_cast<int>(rows.back().size()) < perRow)
            rows.back().push_back(b);
        else
            rows.push_back({b});
    }
    return rows;
}

QSizeF packedSize(const std::vector<LatticeBlock>& blocks,
                  const std::vector<std::vector<int>>& rows)
{
    double width = 0.0;
    double height = 0.0;
    for (size_t r = 0; r < rows.size(); ++r) {
        double rowWidth = 0.0;
        int rowCells = 0;
        for (size_t k = 0; k < rows[r].size(); ++k) {
            const auto& block = blocks[static_cast<size_t>(rows[r][k])];
            rowWidth += block.columns + (k > 0 ? kBlockGapX : 0.0);
            rowCells = std::max(rowCells, block.rows);
        }
        width = std::max(width, rowWidth);
        height += rowCells + LatticeLayout::kLabelHeight + (r > 0 ? kBlockGapY : 0.0);
    }
    return {width, height};
}

// The blocks' cell grids. `fold` splits the negation columns into that many bands of rows: band
// k holds the columns [k * columns, (k + 1) * columns), i.e. the first F predicates' negations.
// Returns false when a block has fewer columns than bands.
bool buildBlocks(const std::vector<BlockBuild>& builds, const std::vector<Placement>& placements,
                 int fold, const logic::ExplanationSpace& space, bool unused,
                 std::vector<LatticeBlock>& blocks, std::vector<std::pair<int, int>>& cellOf)
{
    blocks.clear();
    for (const auto& build : builds) {
        LatticeBlock block = build.block;
        const int patterns = 1 << (std::popcount(block.fMask) + std::popcount(block.gMask));
        if (patterns < fold * 2)
            return false;
        block.columns = patterns / fold;
        block.rows = static_cast<int>(build.fSignatures.size() * build.gSignatures.size()) * fold;
        block.cellNode.assign(static_cast<size_t>(block.columns * block.rows), -1);
        block.label = QStringLiteral("F: ") + setLabel(block.fMask, space.names());
        if (unused)
            block.label += QStringLiteral("  G: ") + setLabel(block.gMask, space.names());
        blocks.push_back(std::move(block));
    }
    std::vector<std::vector<int>> overflow(builds.size());
    cellOf.assign(placements.size(), {0, 0});
    for (size_t i = 0; i < placements.size(); ++i) {
        const Placement& p = placements[i];
        const BlockBuild& build = builds[static_cast<size_t>(p.block)];
        LatticeBlock& block = blocks[static_cast<size_t>(p.block)];
        const auto fRank =
            std::distance(build.fSignatures.begin(), build.fSignatures.find(p.fSignature));
        const auto gRank =
            std::distance(build.gSignatures.begin(), build.gSignatures.find(p.gSignature));
        const int structures = block.rows / fold;
        const int structure =
            static_cast<int>(fRank * static_cast<long>(build.gSignatures.size()) + gRank);
        const int row = (p.column / block.columns) * structures + structure;
        const int column = p.column % block.columns;
        auto& cell = block.cellNode[static_cast<size_t>(row * block.columns + column)];
        // Two classes never share negations and structure; the overflow rows are a safety net so
        // that every class still gets a cell of its own.
        if (cell >= 0) {
            overflow[static_cast<size_t>(p.block)].push_back(static_cast<int>(i));
            continue;
        }
        cell = static_cast<int>(i);
        cellOf[i] = {row, column};
    }
    for (size_t b = 0; b < blocks.size(); ++b) {
        auto& block = blocks[b];
        for (size_t k = 0; k < overflow[b].size(); ++k) {
            const int column = static_cast<int>(k % static_cast<size_t>(block.columns));
            if (column == 0)
                block.cellNode.resize(block.cellNode.size() + static_cast<size_t>(block.columns),
                                      -1);
            const int row = block.rows + static_cast<int>(k / static_cast<size_t>(block.columns));
            block.cellNode[static_cast<size_t>(row * block.columns + column)] = overflow[b][k];
            cellOf[static_cast<size_t>(overflow[b][k])] = {row, column};
        }
        block.rows = static_cast<int>(block.cellNode.size() / static_cast<size_t>(block.columns));
    }
    return true;
}

void placeRows(std::vector<LatticeBlock>& blocks, const std::vector<std::vector<int>>& rows)
{
    double y = 0.0;
    for (const auto& row : rows) {
        double x = 0.0;
        int rowCells = 0;
        for (int b : row) {
            auto& block = blocks[static_cast<size_t>(b)];
            block.labelArea = QRectF(x, y, block.columns, LatticeLayout::kLabelHeight);
            block.cells = QRectF(x, y + LatticeLayout::kLabelHeight, block.columns, block.rows);
            x += block.columns + kBlockGapX;
            rowCells = std::max(rowCells, block.rows);
        }
        y += LatticeLayout::kLabelHeight + rowCells + kBlockGapY;
    }
}

} // namespace

QString displayName(const std::string& name)
{
    if (name.rfind("psi", 0) == 0)
        return QStringLiteral("ψ") + QString::fromStdString(name.substr(3));
    return QString::fromStdString(name);
}

int LatticeLayout::nodeAt(const QPointF& scene) const
{
    for (const auto& block : blocks) {
        if (!block.cells.contains(scene))
            continue;
        const int column = static_cast<int>(std::floor(scene.x() - block.cells.left()));
        const int row = static_cast<int>(std::floor(scene.y() - block.cells.top()));
        if (column < 0 || column >= block.columns || row < 0 || row >= block.rows)
            return -1;
        return block.cellNode[static_cast<size_t>(row * block.columns + column)];
    }
    return -1;
}

LatticeLayout layoutLattice(const logic::ExplanationSpace& space)
{
    LatticeLayout layout;
    const auto& classes = space.classes();
    const bool unused = space.options().unusedPredicates;

    // Blocks by (F set, G set), in a stable order.
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> blockIndex;
    std::vector<BlockBuild> builds;
    std::vector<Placement> placements;
    placements.reserve(classes.size());
    for (const auto& cls : classes) {
        const Explanation& e = cls.canonical;
        const std::uint32_t f = partMask(e, Part::F);
        const std::uint32_t g = partMask(e, Part::G);
        auto [it, inserted] = blockIndex.try_emplace({f, g}, static_cast<int>(builds.size()));
        if (inserted) {
            BlockBuild build;
            build.block.fMask = f;
            build.block.gMask = g;
            builds.push_back(std::move(build));
        }
        BlockBuild& build = builds[static_cast<size_t>(it->second)];
        const std::uint64_t fs = structureSignature(e, Part::F);
        const std::uint64_t gs = structureSignature(e, Part::G);
        build.fSignatures.insert(fs);
        build.gSignatures.insert(gs);
        placements.push_back({it->second, fs, gs, negationColumn(e, f, g)});
    }

    std::vector<int> order(builds.size());
    for (size_t k = 0; k < order.size(); ++k)
        order[k] = static_cast<int>(k);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
        const auto& x = builds[static_cast<size_t>(a)].block;
        const auto& y = builds[static_cast<size_t>(b)].block;
        return std::make_tuple(std::popcount(x.fMask), std::popcount(x.gMask), members(x.fMask),
                               members(x.gMask)) <
               std::make_tuple(std::popcount(y.fMask), std::popcount(y.gMask), members(y.fMask),
                               members(y.gMask));
    });
    std::vector<int> sortedPosition(builds.size());
    for (size_t k = 0; k < order.size(); ++k)
        sortedPosition[static_cast<size_t>(order[k])] = static_cast<int>(k);

    // Cells, for each way of folding the negation columns into rows; keep the packing closest
    // to a 4:3 picture (ties: less folding, then more blocks per row).
    LatticeLayout best;
    double bestScore = -1.0;
    std::vector<std::pair<int, int>> bestCells;
    for (int fold : {1, 2, 4}) {
        std::vector<LatticeBlock> blocks;
        std::vector<std::pair<int, int>> cells;
        if (!buildBlocks(builds, placements, fold, space, unused, blocks, cells))
            continue;
        std::vector<LatticeBlock> sorted;
        for (int b : order)
            sorted.push_back(blocks[static_cast<size_t>(b)]);
        for (int perRow = static_cast<int>(sorted.size()); perRow >= 1; --perRow) {
            const QSizeF size = packedSize(sorted, packRows(sorted, perRow));
            const double score = std::min(4.0 / size.width(), 3.0 / size.height());
            if (score <= bestScore * (1.0 + 1e-9))
                continue;
            bestScore = score;
            best.blocks = sorted;
            bestCells = cells;
            placeRows(best.blocks, packRows(best.blocks, perRow));
        }
    }
    layout.blocks = std::move(best.blocks);
    layout.cellOrigin.resize(classes.size());
    layout.blockOf.resize(classes.size());
    const auto& cellOf = bestCells;

    for (size_t i = 0; i < classes.size(); ++i) {
        const int b = sortedPosition[static_cast<size_t>(placements[i].block)];
        const auto& block = layout.blocks[static_cast<size_t>(b)];
        layout.blockOf[i] = b;
        layout.cellOrigin[i] = block.cells.topLeft() + QPointF(cellOf[i].second, cellOf[i].first);
    }
    for (const auto& block : layout.blocks)
        layout.bounds |= block.labelArea | block.cells;
    return layout;
}

} // namespace ltlens::widgets
