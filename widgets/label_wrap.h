#pragma once

#include <vector>

#include <QString>

class QFontMetricsF;

namespace ltlens::widgets {

// Breaks a Unicode formula "◇(...) ∧ □(...)" into lines for a square node: the □ part starts a
// new line, lines break before ∧/∨, and of the possible breaks the one whose text block is
// closest to square (largest when scaled into a unit square) wins.
std::vector<QString> wrapForSquare(const QString& formula, const QFontMetricsF& metrics);

} // namespace ltlens::widgets
