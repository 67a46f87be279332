#include "distribution_view.h"

#include <algorithm>
#include <cmath>

#include <QHBoxLayout>
#include <QVBoxLayout>
#include <qcustomplot.h>

namespace ltlens::widgets {

void stylePlot(QCustomPlot* plot)
{
    const QPalette pal = plot->palette();
    const QColor text = pal.color(QPalette::Text);
    plot->setBackground(pal.base());
    for (QCPAxis* axis : {plot->xAxis, plot->yAxis}) {
        axis->setBasePen(QPen(text));
        axis->setTickPen(QPen(text));
        axis->setSubTickPen(QPen(text));
        axis->setTickLabelColor(text);
        axis->setLabelColor(text);
        axis->grid()->setPen(QPen(pal.color(QPalette::Mid), 0, Qt::DotLine));
    }
    if (plot->legend) {
        plot->legend->setBrush(pal.base());
        plot->legend->setTextColor(text);
        plot->legend->setBorderPen(QPen(pal.color(QPalette::Mid)));
    }
}

DistributionView::DistributionView(QWidget* parent)
    : QWidget(parent)
    , m_plot(new QCustomPlot(this))
{
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_plot);
    m_plot->setMinimumHeight(110);
    m_target = new QCPBars(m_plot->xAxis, m_plot->yAxis);
    m_candidate = new QCPBars(m_plot->xAxis, m_plot->yAxis);
    m_target->setName(tr("target"));
    m_candidate->setName(tr("candidate"));
    m_target->setBrush(QColor(70, 110, 200, 200));
    m_target->setPen(QPen(QColor(40, 70, 160)));
    m_candidate->setBrush(QColor(235, 140, 40, 200));
    m_candidate->setPen(QPen(QColor(170, 90, 20)));
    auto* group = new QCPBarsGroup(m_plot);
    m_target->setBarsGroup(group);
    m_candidate->setBarsGroup(group);
    m_target->setWidth(0.38);
    m_candidate->setWidth(0.38);
    m_plot->yAxis->setRange(0, 1.05);
    m_plot->yAxis->setLabel(tr("probability"));
    m_plot->legend->setVisible(true);
    // Top left: over the first actions (a grid's "stay" and "left" are the least often taken).
    m_plot->axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignTop | Qt::AlignLeft);
    m_plot->setInteractions(QCP::iSelectPlottables);
    stylePlot(m_plot);
}

void DistributionView::setActionNames(const std::vector<std::string>& names)
{
    m_actions = names;
    QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
    for (size_t k = 0; k < names.size(); ++k)
        ticker->addTick(static_cast<double>(k), QString::fromStdString(names[k]));
    m_plot->xAxis->setTicker(ticker);
    m_plot->xAxis->setRange(-0.6, static_cast<double>(names.size()) - 0.4);
    m_plot->replot();
}

void DistributionView::showBars()
{
    if (m_bars)
        return;
    m_bars = true;
    clearCurves();
    m_target->setVisible(true);
    m_candidate->setVisible(true);
    m_target->addToLegend();
    m_candidate->addToLegend();
    m_plot->axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignTop | Qt::AlignLeft);
    m_plot->yAxis->setRange(0, 1.05);
    m_plot->yAxis->setLabel(tr("probability"));
    setActionNames(m_actions);
}

void DistributionView::clearCurves()
{
    for (QCPGraph* g : m_curves)
        m_plot->removeGraph(g);
    m_curves.clear();
}

void DistributionView::hideBars()
{
    m_bars = false;
    clearCurves();
    m_target->data()->clear();
    m_candidate->data()->clear();
    m_target->setVisible(false);
    m_candidate->setVisible(false);
    m_target->removeFromLegend();
    m_candidate->removeFromLegend();
}

void DistributionView::clearGaussians(const QString& hint)
{
    hideBars();
    m_plot->xAxis->setTicker(QSharedPointer<QCPAxisTicker>(new QCPAxisTicker));
    m_plot->xAxis->setRange(-2.0, 2.0);
    m_plot->yAxis->setRange(0.0, 1.0);
    m_plot->yAxis->setLabel(tr("density"));
    m_plot->xAxis->setLabel(hint);
    m_plot->replot();
}

void DistributionView::setGaussians(const std::vector<double>& target,
                                    const std::vector<double>& candidate,
                                    const std::vector<std::string>& dimensions,
                                    const QString& title)
{
    hideBars();
    const size_t d = dimensions.size();
    if (target.size() != 2 * d || candidate.size() != 2 * d) {
        m_plot->replot();
        return;
    }
    // The x range covers both distributions of every dimension to three standard deviations.
    double lo = -1.0, hi = 1.0, top = 0.0;
    for (const auto* g : {&target, &candidate})
        for (size_t k = 0; k < d; ++k) {
            const double sd = std::exp((*g)[d + k]);
            lo = std::min(lo, (*g)[k] - 3 * sd);
            hi = std::max(hi, (*g)[k] + 3 * sd);
        }
    const int n = 200;
    // The legend goes into the top corner over the lower density: the outer 35% of the range on
    // each side, whichever the curves leave emptier.
    double leftTop = 0.0, rightTop = 0.0;
    const double edge = 0.35 * (hi - lo);
    const QColor colours[2] = {QColor(40, 80, 190), QColor(225, 120, 20)};
    for (size_t k = 0; k < d; ++k) {
        for (int who = 0; who < 2; ++who) {
            const auto& g = who == 0 ? target : candidate;
            const double mean = g[k], sd = std::exp(g[d + k]);
            QVector<double> xs, ys;
            for (int i = 0; i <= n; ++i) {
                const double x = lo + (hi - lo) * i / n;
                const double z = (x - mean) / sd;
                xs << x;
                ys << std::exp(-0.5 * z * z) / (sd * std::sqrt(2 * M_PI));
                top = std::max(top, ys.back());
                if (x <= lo + edge)
                    leftTop = std::max(leftTop, ys.back());
                if (x >= hi - edge)
                    rightTop = std::max(rightTop, ys.back());
            }
            QCPGraph* graph = m_plot->addGraph();
            graph->setData(xs, ys, true);
            QPen pen(colours[who], 2);
            pen.setStyle(k == 0 ? Qt::SolidLine : Qt::DashLine);
            graph->setPen(pen);
            graph->setName(QString("%1 %2")
                               .arg(who == 0 ? tr("target") : tr("candidate"))
                               .arg(QString::fromStdString(dimensions[k])));
            m_curves.push_back(graph);
        }
    }
    m_plot->axisRect()->insetLayout()->setInsetAlignment(
        0, Qt::AlignTop | (leftTop <= rightTop ? Qt::AlignLeft : Qt::AlignRight));
    // When curves reach into that corner too, the y range grows until they pass below the legend
    // (its share of the plot's height from the last layout; before the first one, a guess).
    const double plotHeight = m_plot->axisRect()->height();
    // The last layout may have had fewer entries (the action bars'): never less than the size
    // the current entries ask for, plus the inset margin.
    const double legendBottom =
        std::max(m_plot->legend->outerRect().height() > 0
                     ? m_plot->legend->outerRect().bottom() - m_plot->axisRect()->top()
                     : 0.0,
                 m_plot->legend->minimumOuterSizeHint().height() + 10.0);
    const double legendShare =
        plotHeight > 0 ? std::clamp(legendBottom / plotHeight, 0.0, 0.7) : 0.4;
    const double yTop = std::max(top * 1.08, std::min(leftTop, rightTop) / (0.95 - legendShare));
    m_plot->xAxis->setTicker(QSharedPointer<QCPAxisTicker>(new QCPAxisTicker));
    m_plot->xAxis->setRange(lo, hi);
    m_plot->yAxis->setRange(0, yTop);
    m_plot->yAxis->setLabel(tr("density (before clipping to [-1, 1])"));
    m_plot->xAxis->setLabel(title);
    m_plot->replot();
}

void DistributionView::setDistributions(const std::vector<double>& target,
                                        const std::vector<double>& candidate, const QString& title)
{
    showBars();
    QVector<double> keys, t, c;
    for (size_t k = 0; k < target.size(); ++k) {
        keys << static_cast<double>(k);
        t << target[k];
        c << (k < candidate.size() ? candidate[k] : 0.0);
    }
    m_target->setData(keys, t, true);
    m_candidate->setData(keys, c, true);
    m_plot->xAxis->setLabel(title);
    m_plot->replot();
}

void DistributionView::clear()
{
    showBars();
    m_target->data()->clear();
    m_candidate->data()->clear();
    m_plot->xAxis->setLabel({});
    m_plot->replot();
}

std::vector<double> DistributionView::targetValues() const
{
    std::vector<double> v;
    for (auto it = m_target->data()->constBegin(); it != m_target->data()->constEnd(); ++it)
        v.push_back(it->value);
    return v;
}

std::vector<double> DistributionView::candidateValues() const
{
    std::vector<double> v;
    for (auto it = m_candidate->data()->constBegin(); it != m_candidate->data()->constEnd(); ++it)
        v.push_back(it->value);
    return v;
}

StatePlots::StatePlots(QWidget* parent)
    : QWidget(parent)
    , m_weights(new QCustomPlot(this))
    , m_contributions(new QCustomPlot(this))
{
    // Side by side: the dock is wider than tall.
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_weights);
    layout->addWidget(m_contributions);
    m_weights->addGraph();
    m_weights->xAxis->setLabel(tr("states, by weight"));
    m_weights->yAxis->setLabel(tr("weight w_i"));
    m_weights->graph(0)->setPen(QPen(QColor(70, 110, 200), 1.5));
    m_weights->xAxis->ticker()->setTickCount(3);
    m_contributions->xAxis->setLabel(tr("log10 of w_i KL_i"));
    m_contributions->yAxis->setLabel(tr("states"));
    auto* bars = new QCPBars(m_contributions->xAxis, m_contributions->yAxis);
    bars->setBrush(QColor(235, 140, 40, 200));
    bars->setPen(QPen(QColor(170, 90, 20)));
    for (auto* p : {m_weights, m_contributions}) {
        p->setMinimumHeight(80);
        p->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
        stylePlot(p);
    }
}

namespace {
constexpr double kHistogramDecades = 8.0;
}

void StatePlots::setData(const std::vector<double>& weights,
                         const std::vector<double>& contributions)
{
    std::vector<double> w = weights;
    std::sort(w.begin(), w.end(), std::greater<>());
    QVector<double> x, y;
    for (size_t k = 0; k < w.size(); ++k) {
        x << static_cast<double>(k);
        y << w[k];
    }
    m_weights->graph(0)->setData(x, y, true);
    m_weights->rescaleAxes();
    // Equal weights (a Gaussian target with a state-independent log-std) give a flat line; keep
    // it inside a readable range instead of QCustomPlot's default around it.
    if (!w.empty() && w.front() - w.back() <= 1e-12 * std::max(1e-300, std::abs(w.front())))
        m_weights->yAxis->setRange(0.0, 2.0 * w.front() + 1e-300);
    m_weights->replot();

    // Histogram of log10 contributions (zeros left out), 40 bins.
    std::vector<double> logs;
    for (double c : contributions)
        if (c > 0)
            logs.push_back(std::log10(c));
    auto* bars = qobject_cast<QCPBars*>(m_contributions->plottable(0));
    if (logs.empty() || !bars) {
        if (bars)
            bars->data()->clear();
        m_contributions->replot();
        return;
    }
    const auto [lo, hi] = std::minmax_element(logs.begin(), logs.end());
    // Eight decades below the largest contribution are enough to read; states that agree almost
    // exactly (both policies saturating an action: contributions like 1e-250) go to the first
    // bin instead of stretching the axis.
    const double low = std::max(*lo, *hi - kHistogramDecades);
    const double high = std::max(*hi, low + 1e-9);
    m_contributions->xAxis->setLabel(
        *lo < low ? tr("log10 of w_i KL_i (first bar: <= %1)").arg(low, 0, 'f', 1)
                  : tr("log10 of w_i KL_i"));
    const int bins = 40;
    const double width = (high - low) / bins;
    QVector<double> keys(bins), counts(bins, 0.0);
    for (int b = 0; b < bins; ++b)
        keys[b] = low + (b + 0.5) * width;
    for (double l : logs)
        counts[std::clamp(static_cast<int>((l - low) / width), 0, bins - 1)] += 1;
    bars->setWidth(width * 0.9);
    bars->setData(keys, counts, true);
    m_contributions->rescaleAxes();
    m_contributions->replot();
}

void StatePlots::clear()
{
    m_weights->graph(0)->data()->clear();
    if (auto* bars = qobject_cast<QCPBars*>(m_contributions->plottable(0)))
        bars->data()->clear();
    m_weights->replot();
    m_contributions->replot();
}

} // namespace ltlens::widgets
