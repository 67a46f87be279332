#pragma once

#include "store/run_store.h"

#include <QDialog>

class QTableWidget;

namespace ltlens::gui {

// Lists the runs of a store (number, command, status, start, experiment, candidates, wall time,
// best explanation) so that the user picks one to browse.
class RunsDialog : public QDialog {
    Q_OBJECT
public:
    RunsDialog(const QString& storeName, const std::vector<store::RunSummary>& runs,
               QWidget* parent = nullptr);
    // The chosen run's number, 0 when none.
    std::int64_t selectedRun() const;
    QTableWidget* table() const { return m_table; }

private:
    QTableWidget* m_table;
};

} // namespace ltlens::gui
