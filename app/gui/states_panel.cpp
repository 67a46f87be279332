#include "states_panel.h"

#include "distribution_view.h"
#include "env/registry.h"
#include "logic/printers.h"
#include "scene_view.h"
#include "search/state_captions.h"
#include "search_controller.h"
#include "states_table_model.h"
#include "store/states_csv.h"
#include "util/errors.h"

#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QTableView>
#include <QVBoxLayout>

namespace ltlens::gui {

StatesPanel::StatesPanel(SearchController* controller, QWidget* parent)
    : QSplitter(Qt::Horizontal, parent)
    , m_controller(controller)
{
    setObjectName("split.states");
    m_model = new widgets::StatesTableModel(this);
    auto* proxy = new widgets::StatesSortProxy(this);
    m_proxy = proxy;
    proxy->setSourceModel(m_model);
    proxy->setSortRole(widgets::StatesTableModel::SortRole);
    auto* left = new QWidget(this);
    auto* sl = new QVBoxLayout(left);
    sl->setContentsMargins(0, 0, 0, 0);
    m_caption = new QLabel(left);
    m_caption->setObjectName("statesCaption");
    m_caption->setWordWrap(true);
    m_table = new QTableView(left);
    sl->addWidget(m_caption);
    sl->addWidget(m_table, 1);
    m_table->setModel(m_proxy);
    m_table->setSortingEnabled(true);
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_table->setSelectionMode(QAbstractItemView::SingleSelection);
    m_table->verticalHeader()->hide();
    m_table->setAlternatingRowColors(true);
    // Column widths from the rows in view: measuring all 18k rows would stall the window.
    m_table->horizontalHeader()->setResizeContentsPrecision(0);
    auto* right = new QWidget(this);
    auto* rl = new QVBoxLayout(right);
    rl->setContentsMargins(0, 0, 0, 0);
    // One row, each view the dock's full height: the selected state's distributions and
    // board, then the weights and contributions over all states.
    auto* row = new QHBoxLayout;
    m_distribution = new widgets::DistributionView(right);
    m_scene = new widgets::SceneView(right);
    m_plots = new widgets::StatePlots(right);
    row->addWidget(m_distribution, 3);
    row->addWidget(m_scene, 2);
    row->addWidget(m_plots, 5);
    rl->addLayout(row, 1);
    addWidget(left);
    addWidget(right);
    setStretchFactor(0, 2);
    setStretchFactor(1, 3);
    connect(m_table->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
            [this](const QModelIndex& current) {
                if (current.isValid())
                    showRow(m_proxy->mapToSource(current).row());
            });
}

void StatesPanel::expect(const logic::Explanation& candidate)
{
    m_expectedSpec = QString::fromStdString(
        logic::canonicalString(candidate, m_controller->experiment().predicates.names()));
    clear(m_controller->setup()->sampled
              ? tr("States of %1: computing (an RL candidate is trained first, unless the run "
                   "store keeps its breakdown)…")
                    .arg(m_expectedSpec)
              : tr("States of %1: computing…").arg(m_expectedSpec));
}

void StatesPanel::clear(const QString& caption)
{
    m_shown.reset();
    m_model->clear();
    resetDistribution(m_controller->experiment());
    m_scene->clear();
    m_plots->clear();
    m_caption->setText(caption);
}

void StatesPanel::show(const logic::CanonicalKey& key,
                       std::shared_ptr<const search::StateBreakdown> b)
{
    const auto setup = m_controller->setup();
    if (!setup || !setup->views)
        return;
    const Experiment& ex = m_controller->experiment();
    // Captions and robustness are computed for the rows shown, not for all 18k states.
    const auto captions = search::stateCaptions(*setup, ex.predicates.size());
    const auto describe = [d = captions.describe](int s) { return QString::fromStdString(d(s)); };
    m_model->setBreakdown(b, describe, captions.robustness, ex.predicates.names());
    m_shown = key;
    // Under the optimality gap the KL column holds KL(target || improved step), whose weighted
    // sum is the gap.
    const bool byGap = ex.evaluation.score == ScoreKind::OptimalityGap;
    m_caption->setText(
        (byGap ? tr("States of %1: %2 evaluated states, sorted by their contribution to the "
                    "optimality gap (KL from the target to its improved step).")
               : tr("States of %1: %2 evaluated states, sorted by their contribution to wKL."))
            .arg(m_expectedSpec)
            .arg(b->states.size()));
    m_table->horizontalHeader()->setSortIndicator(3, Qt::DescendingOrder);
    m_table->resizeColumnsToContents();
    m_plots->setData(b->weight, b->contribution);
    if (m_proxy->rowCount() > 0)
        m_table->selectRow(0);
}

void StatesPanel::showCancelled()
{
    m_caption->setText(tr("States of %1: not computed (cancelled); select the candidate again to "
                          "compute them.")
                           .arg(m_expectedSpec));
}

void StatesPanel::resetDistribution(const Experiment& experiment)
{
    const env::ActionSpace actions = experiment.environment.simulator->actionSpace();
    if (!actions.discrete()) {
        m_distribution->clearGaussians(
            tr("select a state: target and candidate Gaussians per action dimension"));
        return;
    }
    m_distribution->setActionNames(env::actionLabels(actions));
    m_distribution->clear();
}

void StatesPanel::exportCsv(const QString& file) const
{
    const auto* b = m_model->breakdown();
    const auto setup = m_controller->setup();
    if (!b || !setup || !m_shown)
        throw InputError("no states are shown: select an evaluated candidate first");
    const auto& names = m_controller->experiment().predicates.names();
    store::writeStatesCsv(*b, search::stateCaptions(*setup, static_cast<int>(names.size())), names,
                          file.toStdString());
}

void StatesPanel::showRow(int row)
{
    const auto* b = m_model->breakdown();
    const auto setup = m_controller->setup();
    if (!b || !setup || row < 0 || row >= static_cast<int>(b->states.size()))
        return;
    const auto r = static_cast<size_t>(row);
    const QString caption =
        tr("weight %1, KL %2").arg(b->weight[r], 0, 'e', 2).arg(b->kl[r], 0, 'e', 2);
    // Gaussian policies: the breakdown holds (mean..., log-std...) per state.
    const auto& views = *setup->views;
    if (views.discreteActions())
        m_distribution->setDistributions(b->targetProbabilities[r], b->candidateProbabilities[r],
                                         caption);
    else
        m_distribution->setGaussians(b->targetProbabilities[r], b->candidateProbabilities[r],
                                     views.actionNames(), caption);
    try {
        m_scene->setScene(views.sceneOfState(b->states[r]));
    } catch (const std::exception& e) {
        // A Python environment that cannot replay the state: no drawing, and why.
        env::Scene none;
        none.caption = e.what();
        m_scene->setScene(none);
        emit message(QString::fromStdString(e.what()));
    }
}

} // namespace ltlens::gui
