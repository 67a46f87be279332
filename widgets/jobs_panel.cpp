#include "jobs_panel.h"

#include "distribution_view.h"
#include "jobs_model.h"

#include <cmath>

#include <QApplication>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QSplitter>
#include <QStyledItemDelegate>
#include <QTableView>
#include <QVBoxLayout>
#include <qcustomplot.h>

namespace ltlens::widgets {

namespace {

// Paints the state column as a progress bar: empty when queued, busy when running, full after.
class ProgressDelegate : public QStyledItemDelegate {
public:
    using QStyledItemDelegate::QStyledItemDelegate;
    void paint(QPainter* painter, const QStyleOptionViewItem& option,
               const QModelIndex& index) const override
    {
        QStyleOptionProgressBar bar;
        bar.rect = option.rect.adjusted(2, 2, -2, -2);
        bar.state = option.state | QStyle::State_Horizontal;
        bar.minimum = 0;
        bar.maximum = 100;
        const int progress = index.data(JobsModel::ProgressRole).toInt();
        // A running exact solve has no fraction to report; a half bar marks it.
        bar.progress = progress < 0 ? 50 : progress;
        bar.text = index.data(Qt::DisplayRole).toString();
        bar.textVisible = true;
        bar.textAlignment = Qt::AlignCenter;
        bar.palette = option.palette;
        const auto state = static_cast<JobsModel::State>(index.data(JobsModel::StateRole).toInt());
        if (state == JobsModel::State::Failed)
            bar.palette.setColor(QPalette::Highlight, QColor(0xd9, 0x30, 0x25));
        else if (state == JobsModel::State::Cancelled || state == JobsModel::State::Cached)
            bar.palette.setColor(QPalette::Highlight, option.palette.color(QPalette::Mid));
        const QWidget* w = option.widget;
        QStyle* style = w ? w->style() : QApplication::style();
        style->drawControl(QStyle::CE_ProgressBar, &bar, painter, w);
    }
};

} // namespace

JobsPanel::JobsPanel(QWidget* parent)
    : QWidget(parent)
    , m_model(new JobsModel(this))
    , m_table(new QTableView(this))
    , m_summary(new QLabel(this))
    , m_cancelOne(new QPushButton(tr("Cancel selected"), this))
    , m_cancelAll(new QPushButton(tr("Cancel all"), this))
    , m_curve(new QCustomPlot(this))
{
    m_table->setModel(m_model);
    m_table->setItemDelegateForColumn(JobsModel::StateColumn, new ProgressDelegate(m_table));
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_table->setSelectionMode(QAbstractItemView::SingleSelection);
    m_table->verticalHeader()->hide();
    m_table->verticalHeader()->setDefaultSectionSize(m_table->fontMetrics().height() + 6);
    m_table->horizontalHeader()->setSectionResizeMode(JobsModel::Candidate, QHeaderView::Stretch);
    m_table->setColumnWidth(JobsModel::StateColumn, 90);
    m_table->setColumnWidth(JobsModel::Kind, 80);
    m_table->setColumnWidth(JobsModel::Start, 45);
    m_table->setColumnWidth(JobsModel::Training,
                            m_table->fontMetrics().horizontalAdvance(QStringLiteral(
                                "1.25M / 2M steps · return -12.3 · entropy 0.812 · ETA 12:34")) +
                                12);
    m_table->setColumnWidth(JobsModel::Milliseconds, 60);
    m_table->setColumnWidth(JobsModel::Sweeps, 60);
    m_table->setWordWrap(false);

    m_curve->setMinimumSize(200, 110);
    m_curve->xAxis->setLabel(tr("sweep"));
    m_curve->yAxis->setLabel(tr("Bellman residual"));
    m_curve->yAxis->setScaleType(QCPAxis::stLogarithmic);
    QSharedPointer<QCPAxisTickerLog> logTicker(new QCPAxisTickerLog);
    m_curve->yAxis->setTicker(logTicker);
    m_curve->yAxis->setNumberFormat("eb");
    m_curve->yAxis->setNumberPrecision(0);
    m_curve->addGraph();
    m_curve->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
    stylePlot(m_curve);

    auto* buttons = new QHBoxLayout;
    buttons->addWidget(m_summary, 1);
    buttons->addWidget(m_cancelOne);
    buttons->addWidget(m_cancelAll);

    // Side by side: the panel usually sits in the wide, low bottom dock.
    auto* split = new QSplitter(Qt::Horizontal, this);
    split->setObjectName("split.jobs");
    split->addWidget(m_table);
    split->addWidget(m_curve);
    split->setStretchFactor(0, 2);
    split->setStretchFactor(1, 1);

    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(2, 2, 2, 2);
    layout->addLayout(buttons);
    layout->addWidget(split, 1);

    connect(m_cancelAll, &QPushButton::clicked, this, &JobsPanel::cancelAllRequested);
    connect(m_cancelOne, &QPushButton::clicked, this, [this] {
        const QModelIndex current = m_table->currentIndex();
        if (const auto* job = m_model->at(current.row());
            job && current.data(JobsModel::CancellableRole).toBool())
            emit cancelJobRequested(job->id);
    });
    connect(m_table->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
            [this](const QModelIndex& current) {
                showCurveOf(current.row());
                updateButtons();
            });
    for (auto signal : {&QAbstractItemModel::rowsInserted, &QAbstractItemModel::rowsRemoved})
        connect(m_model, signal, this, [this] {
            updateSummary();
            updateButtons();
        });
    connect(m_model, &QAbstractItemModel::dataChanged, this,
            [this](const QModelIndex& topLeft, const QModelIndex& bottomRight) {
                updateSummary();
                updateButtons();
                // The selected training's curve grows while it runs; with none selected, the
                // plot follows the training that reported last.
                // Only RL trainings fill the Training column; it appears with the first one.
                if (m_table->isColumnHidden(JobsModel::Training))
                    if (const auto* job = m_model->at(topLeft.row()); job && job->training)
                        m_table->showColumn(JobsModel::Training);
                const int current = m_table->currentIndex().row();
                if (current >= topLeft.row() && current <= bottomRight.row())
                    showCurveOf(current);
                else if (current < 0)
                    if (const auto* job = m_model->at(topLeft.row());
                        job && job->state == JobsModel::State::Running && !job->liveCurve.empty())
                        showCurveOf(topLeft.row());
            });
    connect(m_model, &QAbstractItemModel::modelReset, this, [this] {
        updateSummary();
        updateButtons();
        showCurveOf(-1);
        m_table->hideColumn(JobsModel::Training);
    });
    m_table->hideColumn(JobsModel::Training);
    updateSummary();
    updateButtons();
}

bool JobsPanel::showCurveOf(int row)
{
    const auto* job = m_model->at(row);
    QVector<double> x, y;
    // Soft VI reports its Bellman residual per sweep (log scale); RL learners their mean
    // episode return against environment steps.
    const bool finishedRl = job && job->evaluation && !job->evaluation->curveSteps.empty();
    const bool liveRl = !finishedRl && job && !job->liveCurve.empty();
    const bool rl = finishedRl || liveRl;
    if (finishedRl) {
        const auto& e = *job->evaluation;
        for (size_t k = 0; k < e.curveSteps.size() && k < e.curveReturns.size(); ++k) {
            x.push_back(static_cast<double>(e.curveSteps[k]) / 1e3);
            y.push_back(static_cast<double>(e.curveReturns[k]));
        }
    } else if (liveRl) {
        for (const auto& [steps, meanReturn] : job->liveCurve) {
            x.push_back(steps / 1e3);
            y.push_back(meanReturn);
        }
    } else if (job && job->evaluation) {
        const auto& r = job->evaluation->residuals;
        for (size_t k = 0; k < r.size(); ++k)
            if (r[k] > 0.0f && std::isfinite(r[k])) {
                x.push_back(static_cast<double>(k + 1));
                y.push_back(static_cast<double>(r[k]));
            }
    }
    if (rl != m_curveIsReturn) {
        m_curveIsReturn = rl;
        // Thousands of steps: a training's millions would crowd the tick labels.
        m_curve->xAxis->setLabel(rl ? tr("environment steps (thousands)") : tr("sweep"));
        m_curve->yAxis->setLabel(rl ? tr("mean episode return") : tr("Bellman residual"));
        m_curve->yAxis->setScaleType(rl ? QCPAxis::stLinear : QCPAxis::stLogarithmic);
        if (rl) {
            m_curve->yAxis->setTicker(QSharedPointer<QCPAxisTicker>(new QCPAxisTicker));
            m_curve->yAxis->setNumberFormat("g");
            m_curve->yAxis->setNumberPrecision(3);
        } else {
            m_curve->yAxis->setTicker(QSharedPointer<QCPAxisTickerLog>(new QCPAxisTickerLog));
            m_curve->yAxis->setNumberFormat("eb");
            m_curve->yAxis->setNumberPrecision(0);
        }
    }
    m_curve->graph(0)->setData(x, y, true);
    m_curve->graph(0)->setPen(QPen(palette().color(QPalette::Highlight), 1.5));
    if (!x.isEmpty()) {
        m_curve->xAxis->setRange(rl ? 0.0 : 1.0, x.back());
        double lo = y.front(), hi = y.front();
        for (double v : y) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (rl) {
            const double pad = std::max(0.05, 0.1 * (hi - lo));
            m_curve->yAxis->setRange(lo - pad, hi + pad);
        } else {
            m_curve->yAxis->setRange(lo / 2, hi * 2);
        }
    }
    stylePlot(m_curve);
    m_curve->replot();
    return !x.isEmpty();
}

void JobsPanel::updateSummary()
{
    using S = JobsModel::State;
    m_summary->setText(tr("%1 running · %2 queued · %3 done · %4 cached · %5 failed")
                           .arg(m_model->count(S::Running))
                           .arg(m_model->count(S::Queued))
                           .arg(m_model->count(S::Done))
                           .arg(m_model->count(S::Cached))
                           .arg(m_model->count(S::Failed)));
}

void JobsPanel::updateButtons()
{
    const QModelIndex current = m_table->currentIndex();
    m_cancelOne->setEnabled(current.isValid() && current.data(JobsModel::CancellableRole).toBool());
    using S = JobsModel::State;
    m_cancelAll->setEnabled(m_model->count(S::Running) + m_model->count(S::Queued) > 0);
}

} // namespace ltlens::widgets
