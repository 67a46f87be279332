#pragma once

#include "experiment/experiment.h"
#include "learn/rl/rl_config.h"
#include "search/train_target.h"

#include <chrono>
#include <optional>
#include <thread>

#include <QDialog>

class QComboBox;
class QCustomPlot;
class QDialogButtonBox;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace ltlens::gui {

// Run > Train target: trains a target policy for a formula (or the environment's own reward)
// with a learner, a seed and a budget of the user's choice, draws its learning curve while it
// trains, writes the policy file and offers to open it as the experiment's target. The training
// runs on a thread of its own; closing the dialog cancels it.
class TrainTargetDialog : public QDialog {
    Q_OBJECT
public:
    TrainTargetDialog(const Experiment& experiment, const QString& spec, QWidget* parent = nullptr);
    ~TrainTargetDialog() override;

    // For tests and scripts: the fields a user fills in, and the Train button.
    void setSpec(const QString& spec);
    void setOutput(const QString& file);
    void setLearner(const QString& type);
    void setSteps(int steps);
    // Starts the training; false, with the reason in the status line, when a field is bad.
    bool start();
    bool isTraining() const { return m_thread.joinable() && !m_done; }
    QString status() const;
    int curvePoints() const;
    // Learning-curve points shown while the latest training ran.
    int progressReports() const { return static_cast<int>(m_live.size()); }
    QString writtenFile() const { return m_written; }

signals:
    void trained(const QString& file);
    void openAsTarget(const QString& file);

protected:
    void reject() override;

private:
    void onProgress(const learn::TrainProgress& p);
    void onTrained(const search::TrainedTarget& target, double seconds);
    void onFailed(const QString& message);
    void updateFields();
    void setBusy(bool busy);
    void setStatus(const QString& text, bool error = false);
    void showCurve(const std::vector<learn::TrainProgress>& curve, bool sweeps);
    void stopTraining();

    Experiment m_experiment;
    QComboBox* m_target;
    QLineEdit* m_spec;
    QComboBox* m_learner;
    QSpinBox* m_seed;
    QSpinBox* m_steps;
    QComboBox* m_format;
    QLineEdit* m_output;
    QProgressBar* m_progress;
    QCustomPlot* m_curve;
    QLabel* m_status;
    QPushButton* m_train;
    QPushButton* m_open;
    QDialogButtonBox* m_buttons;
    std::vector<learn::TrainProgress> m_live;
    std::chrono::steady_clock::time_point m_lastDraw;
    std::jthread m_thread;
    bool m_done = true;
    QString m_written;
};

} // namespace ltlens::gui
