#pragma once

#include <string>
#include <vector>

#include <QWidget>

class QCustomPlot;
class QCPBars;
class QCPGraph;

namespace ltlens::widgets {

// Target against candidate action distributions at one state: bars of probabilities (discrete
// actions) or, per action dimension, the two Gaussian densities (continuous actions).
class DistributionView : public QWidget {
    Q_OBJECT
public:
    explicit DistributionView(QWidget* parent = nullptr);
    void setActionNames(const std::vector<std::string>& names);
    void setDistributions(const std::vector<double>& target, const std::vector<double>& candidate,
                          const QString& title);
    // Gaussian policies: target and candidate are (mean..., log-std...) with one pair per entry
    // of `dimensions`; each dimension is drawn as two density curves (target solid blue,
    // candidate orange; the second dimension dashed).
    void setGaussians(const std::vector<double>& target, const std::vector<double>& candidate,
                      const std::vector<std::string>& dimensions, const QString& title);
    void clear();
    // Continuous actions before a state is chosen: an empty density plot with a hint, not the
    // discrete actions' bars.
    void clearGaussians(const QString& hint);
    QCustomPlot* plot() const { return m_plot; }
    bool showsGaussians() const { return !m_curves.empty(); }
    bool showsBars() const { return m_bars; }
    std::vector<double> targetValues() const;
    std::vector<double> candidateValues() const;

private:
    QCustomPlot* m_plot;
    QCPBars* m_target;
    QCPBars* m_candidate;
    std::vector<QCPGraph*> m_curves;
    std::vector<std::string> m_actions;
    bool m_bars = true;
    void clearCurves();
    void hideBars();
    void showBars(); // back from Gaussian curves to probability bars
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
