#pragma once

#include "logic/explanation.h"
#include "search/screen.h"

#include <vector>

#include <QDialog>

class QTableWidget;

namespace ltlens::gui {

// Run > Screen: every class of the space ranked by behavioural fidelity against a uniform
// random policy (lift), before any training. Double-clicking a row selects its candidate.
class ScreenDialog : public QDialog {
    Q_OBJECT
public:
    ScreenDialog(const std::vector<search::ScreenRow>& rows,
                 const std::vector<logic::Explanation>& formulas, const QString& how,
                 QWidget* parent = nullptr);
    QTableWidget* table() const { return m_table; }

signals:
    void candidateChosen(const ltlens::logic::Explanation& candidate);

private:
    QTableWidget* m_table;
    std::vector<logic::Explanation> m_formulas; // row k's formula, in rank order
};

} // namespace ltlens::gui
