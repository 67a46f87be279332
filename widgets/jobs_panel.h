#pragma once

#include <QWidget>

class QCustomPlot;
class QLabel;
class QPushButton;
class QTableView;

namespace ltlens::widgets {

class JobsModel;

// The jobs table (state as a progress bar), cancel buttons, and the convergence curve of the
// selected job for learners that report one (soft VI: Bellman residual per sweep).
class JobsPanel : public QWidget {
    Q_OBJECT
public:
    explicit JobsPanel(QWidget* parent = nullptr);
    JobsModel* model() const { return m_model; }
    QTableView* table() const { return m_table; }
    QCustomPlot* curvePlot() const { return m_curve; }
    // Shows the convergence curve of the job in `row` (view order); false when it has none.
    bool showCurveOf(int row);

signals:
    void cancelJobRequested(int id);
    void cancelAllRequested();

private:
    void updateSummary();
    void updateButtons();

    JobsModel* m_model;
    QTableView* m_table;
    QLabel* m_summary;
    QPushButton* m_cancelOne;
    QPushButton* m_cancelAll;
    QCustomPlot* m_curve;
    bool m_curveIsReturn = false; // RL learning curve shown (else the soft-VI residual)
};

} // namespace ltlens::widgets
