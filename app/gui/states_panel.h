#pragma once

#include "logic/explanation.h"
#include "search/evaluation.h"

#include <memory>
#include <optional>

#include <QSplitter>

class QLabel;
class QSortFilterProxyModel;
class QTableView;

namespace ltlens {
struct Experiment;
}

namespace ltlens::widgets {
class DistributionView;
class SceneView;
class StatePlots;
class StatesTableModel;
} // namespace ltlens::widgets

namespace ltlens::gui {

class SearchController;

// The states dock: one candidate's evaluated states (weight, KL, contribution, robustness) in a
// sortable table, the selected state's action distributions and drawing, and the weights and
// contributions over all states. It shows what it is given and never a candidate's states
// under another's name: the window asks for a breakdown (expect), and shows it when it comes.
class StatesPanel : public QSplitter {
    Q_OBJECT
public:
    StatesPanel(SearchController* controller, QWidget* parent = nullptr);

    // The states of `candidate` were asked for: the panel clears and says they are computed.
    void expect(const logic::Explanation& candidate);
    void clear(const QString& caption);
    // The breakdown of `key`, the candidate last expected.
    void show(const logic::CanonicalKey& key, std::shared_ptr<const search::StateBreakdown> b);
    // The run was cancelled before the expected breakdown came.
    void showCancelled();
    // The distributions view's axes for the experiment's actions (bars or Gaussians).
    void resetDistribution(const Experiment& experiment);
    // Writes the shown states as CSV; InputError when none are shown.
    void exportCsv(const QString& file) const;

    const std::optional<logic::CanonicalKey>& shownKey() const { return m_shown; }
    // The formula of the candidate last expected (empty before any).
    const QString& expectedSpec() const { return m_expectedSpec; }
    QTableView* table() const { return m_table; }
    widgets::DistributionView* distribution() const { return m_distribution; }
    widgets::StatePlots* plots() const { return m_plots; }

signals:
    // Something the status bar should say (a state a Python environment cannot draw).
    void message(const QString& text);

private:
    void showRow(int row);

    SearchController* m_controller;
    widgets::StatesTableModel* m_model = nullptr;
    QSortFilterProxyModel* m_proxy = nullptr;
    QTableView* m_table = nullptr;
    QLabel* m_caption = nullptr; // whose states the table shows, or that they are computed
    widgets::DistributionView* m_distribution = nullptr;
    widgets::SceneView* m_scene = nullptr;
    widgets::StatePlots* m_plots = nullptr;
    std::optional<logic::CanonicalKey> m_shown;
    QString m_expectedSpec;
};

} // namespace ltlens::gui
