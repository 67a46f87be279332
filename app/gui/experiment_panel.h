#pragma once

#include "experiment/experiment.h"

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <QWidget>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QFormLayout;
class QLabel;
class QSpinBox;
class QTreeWidget;
class QTreeWidgetItem;

namespace ltlens::gui {

// Shows and edits the experiment: environment, predicate thresholds, learner and search
// settings, and below them every other field of the experiment file (the environment's own
// settings included) in a tree. Edits become "--set" style overrides, so the core validates
// them exactly as it validates files; its message is shown next to the field it names.
class ExperimentPanel : public QWidget {
    Q_OBJECT
public:
    explicit ExperimentPanel(QWidget* parent = nullptr);
    void setExperiment(const Experiment& experiment, const QString& path);
    // Overrides for every field that differs from the loaded experiment.
    std::vector<std::string> overrides() const;
    // Shows a validation message next to the field it names (or at the bottom).
    void showError(const QString& message);
    void clearErrors();
    QString errorFor(const std::string& field) const;

signals:
    void applyRequested(const std::vector<std::string>& overrides);
    void saveRequested(const std::vector<std::string>& overrides);

private:
    void addField(QFormLayout* form, const QString& label, const std::string& field,
                  QWidget* editor);
    // The tree of every field the form above does not edit, from the experiment as it writes
    // itself (toJson); a leaf's value is edited as JSON (strings as plain text).
    void fillOtherSettings(const Experiment& experiment);
    void addSettingItems(QTreeWidgetItem* parent, const std::string& path,
                         const nlohmann::json& value);
    void otherOverrides(std::vector<std::string>& out) const;

    Experiment m_loaded;
    QLabel* m_file;
    QLabel* m_environment;
    QFormLayout* m_predicateForm;
    std::vector<QDoubleSpinBox*> m_thresholds;
    QDoubleSpinBox* m_gamma;
    QDoubleSpinBox* m_temperature;
    QComboBox* m_learnerType;
    QCheckBox* m_calibrate;
    QSpinBox* m_ppoSteps;
    QSpinBox* m_starts;
    QSpinBox* m_seed;
    QSpinBox* m_maxSteps;
    QSpinBox* m_extension;
    QCheckBox* m_expansion;
    QCheckBox* m_clauses;
    QCheckBox* m_unused;
    QCheckBox* m_weighted;
    QComboBox* m_kl;
    QComboBox* m_score;
    QComboBox* m_states;
    QDoubleSpinBox* m_threshold;
    QComboBox* m_strategy;
    QTreeWidget* m_otherSettings;
    std::map<std::string, QTreeWidgetItem*> m_settingItems; // leaf path -> its item
    QLabel* m_general;
    std::map<std::string, QLabel*> m_errors;
};

} // namespace ltlens::gui
