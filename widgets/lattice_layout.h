#pragma once

#include "logic/space.h"

#include <vector>

#include <QRectF>
#include <QString>

namespace ltlens::widgets {

// Where every canonical class of a space sits in the lattice view. Scene units: one cell is 1x1.
//
// The scheme, deterministic and computed once per space:
//  * Blocks: classes with the same predicates in phi_F (and, with unused predicates, the same in
//    phi_G) form a block, labelled e.g. "F: {ψ_ba_rf, ψ_ra_bf}". Blocks are ordered by the size of
//    the F set, then by its predicates, and packed in rows (one block size per row group) with
//    as many blocks per row as makes the whole lattice closest to a 4:3 picture.
//  * Columns inside a block: the negation pattern, the F predicates' negations as the high bits
//    and the G predicates' as the low bits (column 0 has no negation, the last negates all).
//  * Rows inside a block: the clause structure, F's structure major and G's minor. A part's
//    structure is its normal form and clause split, ordered single clause (CNF, then DNF) before
//    two clauses (CNF, then DNF) and then by which predicates share a clause.
//  * Folding: when it brings the picture closer to 4:3, the negation columns are cut into 2 or 4
//    bands stacked vertically (band k = the k-th value of the highest negation bits, i.e. of the
//    first F predicates), each band repeating the structure rows.
// So moving right flips negations, moving down changes normal forms and clauses, and moving to
// another block moves predicates between F and G, the three kinds of bit flip of the paper.
struct LatticeBlock {
    std::uint32_t fMask = 0;
    std::uint32_t gMask = 0;
    QString label;
    QRectF cells;     // the cell grid
    QRectF labelArea; // above the grid
    int columns = 0;
    int rows = 0;
    std::vector<int> cellNode; // row-major; class index or -1
};

struct LatticeLayout {
    static constexpr double kNodeSize = 0.84; // node square inside its unit cell
    static constexpr double kLabelHeight = 2.0;

    std::vector<LatticeBlock> blocks;
    std::vector<QPointF> cellOrigin; // per class index: top-left corner of its cell
    std::vector<int> blockOf;        // per class index
    QRectF bounds;

    QRectF nodeRect(int node) const
    {
        const double inset = (1.0 - kNodeSize) / 2.0;
        const QPointF& o = cellOrigin[static_cast<size_t>(node)];
        return {o.x() + inset, o.y() + inset, kNodeSize, kNodeSize};
    }
    QPointF nodeCentre(int node) const
    {
        return cellOrigin[static_cast<size_t>(node)] + QPointF(0.5, 0.5);
    }
    // The class whose node square contains the scene point, or -1.
    int nodeAt(const QPointF& scene) const;
};

LatticeLayout layoutLattice(const logic::ExplanationSpace& space);

// "ψ_ba_rf" for "psi_ba_rf", as the printers spell names.
QString displayName(const std::string& name);

} // namespace ltlens::widgets
