#pragma once

#include "store/run_result.h"

#include <cstdint>
#include <vector>

#include <QDialog>

class QTableWidget;

namespace ltlens::gui {

// Runs of one experiment side by side (seeds, ablations, settings), from a run store: a row per
// run in the paper's layout with the settings it differs in, each pair's agreement (common
// candidates, Kendall's tau, wKL differences, answers in each other's plausible sets), and every
// candidate's wKL in every run with its plausible-set membership.
class RunCompareDialog : public QDialog {
    Q_OBJECT
public:
    // `ids[k]` is the number of `runs[k]` in its store; `note` (may be empty) says what differs
    // when runs of different experiments are compared anyway.
    RunCompareDialog(const QString& storeName, const std::vector<std::int64_t>& ids,
                     const std::vector<store::RunResult>& runs, const QString& note,
                     QWidget* parent = nullptr);

    QTableWidget* runsTable() const { return m_runs; }
    QTableWidget* pairsTable() const { return m_pairs; }
    QTableWidget* candidatesTable() const { return m_candidates; }
    // The runs table as Markdown, the paper's layout with a row per run (Copy table).
    QString runsMarkdown() const;

private:
    void fillRuns(const std::vector<std::int64_t>& ids, const std::vector<store::RunResult>& runs);
    void fillPairs(const std::vector<std::int64_t>& ids, const std::vector<store::RunResult>& runs);
    void fillCandidates(const std::vector<std::int64_t>& ids,
                        const std::vector<store::RunResult>& runs);

    QTableWidget* m_runs;
    QTableWidget* m_pairs;
    QTableWidget* m_candidates;
};

} // namespace ltlens::gui
