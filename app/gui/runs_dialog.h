#pragma once

#include "store/run_store.h"

#include <QDialog>

class QTableWidget;

namespace ltlens::gui {

// Lists the runs of a store (number, command, status, start, experiment, candidates, wall time,
// best explanation) so that the user picks one to browse, or two or more to compare.
class RunsDialog : public QDialog {
    Q_OBJECT
public:
    RunsDialog(const QString& storeName, const std::vector<store::RunSummary>& runs,
               QWidget* parent = nullptr);
    // The chosen run's number, 0 when none.
    std::int64_t selectedRun() const;
    // Every selected run's number, in the table's order.
    std::vector<std::int64_t> selectedRuns() const;
    // Accepted with Compare (two or more runs selected) rather than Open.
    bool compareChosen() const { return m_compare; }
    QTableWidget* table() const { return m_table; }

private:
    QTableWidget* m_table;
    bool m_compare = false;
};

} // namespace ltlens::gui
