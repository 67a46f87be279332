#pragma once

#include <string>
#include <vector>

#include <QWidget>

class QCustomPlot;
class QCPBars;

namespace ltlens::widgets {

// Target against candidate action probabilities at one state (discrete actions).
class DistributionView : public QWidget {
    Q_OBJECT
public:
    explicit DistributionView(QWidget* parent = nullptr);
    void setActionNames(const std::vector<std::string>& names);
    void setDistributions(const std::vector<double>& target, const std::vector<double>& candidate,
                          const QString& title);
    void clear();
    QCustomPlot* plot() const { return m_plot; }
    std::vector<double> targetValues() const;
    std::vector<double> candidateValues() const;

private:
    QCustomPlot* m_plot;
    QCPBars* m_target;
    QCPBars* m_candidate;
    std::vector<std::string> m_actions;
};

// Sorted weights and a histogram of KL contributions over every evaluated state.
class StatePlots : public QWidget {
    Q_OBJECT
public:
    explicit StatePlots(QWidget* parent = nullptr);
    void setData(const std::vector<double>& weights, const std::vector<double>& contributions);
    void clear();
    QCustomPlot* weightsPlot() const { return m_weights; }
    QCustomPlot* contributionsPlot() const { return m_contributions; }

private:
    QCustomPlot* m_weights;
    QCustomPlot* m_contributions;
};

// Both plots follow the palette (light and dark themes).
void stylePlot(QCustomPlot* plot);

} // namespace ltlens::widgets
