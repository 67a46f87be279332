#include "experiment_panel.h"

#include <nlohmann/json.hpp>
#include <sstream>

#include <QCheckBox>
#include <QColor>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRegularExpressionValidator>
#include <QScrollArea>
#include <QSpinBox>
#include <QStyledItemDelegate>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <ltlens/environment.h>

namespace ltlens::gui {

namespace {

QDoubleSpinBox* doubleBox(double lo, double hi, int decimals, double step)
{
    auto* box = new QDoubleSpinBox;
    box->setRange(lo, hi);
    box->setDecimals(decimals);
    box->setSingleStep(step);
    return box;
}

QSpinBox* intBox(int lo, int hi)
{
    auto* box = new QSpinBox;
    box->setRange(lo, hi);
    return box;
}

std::string number(double v)
{
    std::ostringstream s;
    s.precision(12);
    s << v;
    return s.str();
}

} // namespace

namespace {

// Typed editing of the "every other setting" tree, from the type of the loaded value: numbers
// take only numbers (integers only integers), true/false fields are check boxes (no editor),
// text and lists are edited as they are. The file reader still validates every value.
class SettingDelegate : public QStyledItemDelegate {
public:
    using QStyledItemDelegate::QStyledItemDelegate;

    QWidget* createEditor(QWidget* parent, const QStyleOptionViewItem& option,
                          const QModelIndex& index) const override
    {
        QWidget* editor = QStyledItemDelegate::createEditor(parent, option, index);
        auto* line = qobject_cast<QLineEdit*>(editor);
        const auto loaded = nlohmann::json::parse(index.data(Qt::UserRole).toString().toStdString(),
                                                  nullptr, false);
        if (!line || loaded.is_discarded())
            return editor;
        static const QRegularExpression integer(QStringLiteral("-?[0-9]+"));
        static const QRegularExpression number(
            QStringLiteral("[-+]?([0-9]+[.]?[0-9]*|[.][0-9]+)([eE][-+]?[0-9]+)?"));
        if (loaded.is_number_integer())
            line->setValidator(new QRegularExpressionValidator(integer, line));
        else if (loaded.is_number())
            line->setValidator(new QRegularExpressionValidator(number, line));
        return editor;
    }
};

} // namespace

ExperimentPanel::ExperimentPanel(QWidget* parent)
    : QWidget(parent)
    , m_file(new QLabel)
    , m_environment(new QLabel)
    , m_gamma(doubleBox(0.0, 0.9999, 4, 0.01))
    , m_temperature(doubleBox(0.00001, 100.0, 5, 0.001))
    , m_learnerType(new QComboBox)
    , m_calibrate(new QCheckBox(tr("calibrate τ to the target's entropy")))
    , m_ppoSteps(intBox(1000, 100000000))
    , m_starts(intBox(1, 100000))
    , m_seed(intBox(0, 1000000000))
    , m_maxSteps(intBox(1, 100000))
    , m_extension(intBox(0, 1000))
    , m_expansion(new QCheckBox(tr("expansion at local optima")))
    , m_clauses(new QCheckBox(tr("two-clause parts")))
    , m_unused(new QCheckBox(tr("allow unused predicates")))
    , m_weighted(new QCheckBox(tr("weighted KL")))
    , m_kl(new QComboBox)
    , m_score(new QComboBox)
    , m_states(new QComboBox)
    , m_threshold(doubleBox(-1e6, 1e6, 4, 0.01))
    , m_strategy(new QComboBox)
    , m_otherSettings(new QTreeWidget)
    , m_general(new QLabel)
{
    m_kl->addItems({"candidate||target", "target||candidate"});
    m_score->addItems({"wkl", "optimality-gap"});
    m_score->setToolTip(tr("wkl: the paper's score, a policy trained per candidate; "
                           "optimality-gap: how far the target is from soft-optimal under each "
                           "candidate, nothing trained (exact models; docs/method.md)"));
    m_states->addItems({"all", "candidate-non-trap", "both-non-trap", "target-visits"});
    m_learnerType->addItems({"soft-vi", "ppo", "sac"});
    m_learnerType->setToolTip(tr("soft-vi: exact, milliseconds per candidate; ppo: the paper's "
                                 "pipeline, seconds to minutes per candidate; sac: off-policy, "
                                 "continuous actions (docs/learners.md)"));
    m_strategy->addItems({"paper", "exhaustive", "auto", "racing"});
    m_strategy->setToolTip(tr("paper: the paper's multi-start search; exhaustive: every class; "
                              "auto: every class when it fits the budget, else adaptive starts; "
                              "racing: RL candidates by successive halving (docs/method.md)"));
    m_ppoSteps->setSingleStep(10000);
    auto* inner = new QWidget;
    auto* layout = new QVBoxLayout(inner);
    m_file->setWordWrap(true);
    m_environment->setWordWrap(true);
    layout->addWidget(m_file);
    layout->addWidget(m_environment);

    auto* predicates = new QGroupBox(tr("Predicates (f(s) < or > threshold)"));
    m_predicateForm = new QFormLayout(predicates);
    layout->addWidget(predicates);

    auto* learner = new QGroupBox(tr("Learner for candidates"));
    auto* lf = new QFormLayout(learner);
    addField(lf, tr("learner"), "learner.type", m_learnerType);
    addField(lf, tr("discount γ"), "learner.gamma", m_gamma);
    addField(lf, tr("temperature τ"), "learner.temperature", m_temperature);
    addField(lf, {}, "learner.calibrate_temperature", m_calibrate);
    addField(lf, tr("PPO steps"), "learner.ppo.steps", m_ppoSteps);
    const auto learnerChanged = [this] {
        const bool exact = m_learnerType->currentText() == "soft-vi";
        m_temperature->setEnabled(exact);
        m_calibrate->setEnabled(exact);
        m_ppoSteps->setEnabled(!exact);
    };
    connect(m_learnerType, &QComboBox::currentTextChanged, this, learnerChanged);
    learnerChanged();
    layout->addWidget(learner);

    auto* evaluation = new QGroupBox(tr("Evaluation"));
    auto* ef = new QFormLayout(evaluation);
    addField(ef, tr("score"), "evaluation.score", m_score);
    addField(ef, tr("KL direction"), "evaluation.kl", m_kl);
    addField(ef, tr("states"), "evaluation.states", m_states);
    addField(ef, {}, "evaluation.weighted", m_weighted);
    addField(ef, tr("return threshold"), "evaluation.return_threshold", m_threshold);
    layout->addWidget(evaluation);

    auto* search = new QGroupBox(tr("Search"));
    auto* sf = new QFormLayout(search);
    addField(sf, tr("strategy"), "search.strategy", m_strategy);
    addField(sf, tr("starts"), "search.starts", m_starts);
    addField(sf, tr("seed"), "search.seed", m_seed);
    addField(sf, tr("N_max"), "search.max_steps", m_maxSteps);
    addField(sf, tr("N_ext"), "search.extension_steps", m_extension);
    addField(sf, {}, "search.expansion", m_expansion);
    addField(sf, {}, "search.clauses", m_clauses);
    addField(sf, {}, "search.unused_predicates", m_unused);
    layout->addWidget(search);

    auto* others = new QGroupBox(tr("Every other setting"));
    auto* of = new QVBoxLayout(others);
    m_otherSettings->setObjectName("otherSettings");
    m_otherSettings->setColumnCount(2);
    m_otherSettings->setHeaderLabels({tr("Field"), tr("Value")});
    m_otherSettings->setToolTip(
        tr("Every field of the experiment file the form above does not show; double-click a "
           "value to edit it (numbers, [lists] as JSON, text as it is; tick true/false "
           "fields)"));
    m_otherSettings->setEditTriggers(QAbstractItemView::DoubleClicked |
                                     QAbstractItemView::EditKeyPressed);
    m_otherSettings->setItemDelegateForColumn(1, new SettingDelegate(m_otherSettings));
    m_otherSettings->header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
    m_otherSettings->setMinimumHeight(220);
    of->addWidget(m_otherSettings);
    layout->addWidget(others);

    m_general->setWordWrap(true);
    m_general->setStyleSheet("color: #d93025");
    m_general->hide();
    layout->addWidget(m_general);
    auto* buttons = new QHBoxLayout;
    auto* apply = new QPushButton(tr("Apply"));
    auto* save = new QPushButton(tr("Save as new experiment..."));
    buttons->addWidget(apply);
    buttons->addWidget(save);
    layout->addLayout(buttons);
    layout->addStretch(1);
    connect(apply, &QPushButton::clicked, this, [this] { emit applyRequested(overrides()); });
    connect(save, &QPushButton::clicked, this, [this] { emit saveRequested(overrides()); });

    auto* scroll = new QScrollArea;
    scroll->setWidget(inner);
    scroll->setWidgetResizable(true);
    auto* outer = new QVBoxLayout(this);
    outer->setContentsMargins(0, 0, 0, 0);
    outer->addWidget(scroll);
}

void ExperimentPanel::addField(QFormLayout* form, const QString& label, const std::string& field,
                               QWidget* editor)
{
    editor->setObjectName(QString::fromStdString(field));
    auto* box = new QWidget;
    auto* v = new QVBoxLayout(box);
    v->setContentsMargins(0, 0, 0, 0);
    v->setSpacing(1);
    v->addWidget(editor);
    auto* error = new QLabel;
    error->setStyleSheet("color: #d93025");
    error->setWordWrap(true);
    error->hide();
    v->addWidget(error);
    m_errors[field] = error;
    if (label.isEmpty())
        form->addRow(box);
    else
        form->addRow(label, box);
}

void ExperimentPanel::setExperiment(const Experiment& experiment, const QString& path)
{
    m_loaded = experiment;
    clearErrors();
    m_file->setText(
        tr("<b>%1</b><br>%2").arg(QString::fromStdString(experiment.name), path.toHtmlEscaped()));
    const auto& environment = experiment.environment;
    QString summary = QString::fromStdString(environment.simulator->summary());
    if (summary.isEmpty())
        summary = QString::fromStdString(environment.name());
    if (!environment.pluginGiven.empty())
        summary +=
            tr(", plugin %1")
                .arg(QFileInfo(QString::fromStdString(environment.plugin.string())).fileName());
    if (environment.exact())
        m_environment->setText(tr("Environment: %1; exact model, every state").arg(summary));
    else
        m_environment->setText(tr("Environment: %1; %2 states sampled from target rollouts")
                                   .arg(summary)
                                   .arg(experiment.evaluation.samples));
    for (auto it = m_errors.begin(); it != m_errors.end();)
        it = it->first.rfind("predicates[", 0) == 0 ? m_errors.erase(it) : std::next(it);
    while (m_predicateForm->rowCount() > 0)
        m_predicateForm->removeRow(0);
    m_thresholds.clear();
    for (int i = 0; i < experiment.predicates.size(); ++i) {
        const auto& p = experiment.predicates[i];
        const std::string field = "predicates[" + std::to_string(i) + "].threshold";
        auto* box = doubleBox(-1e6, 1e6, 3, 0.5);
        box->setValue(p.threshold);
        box->setToolTip(QString::fromStdString(p.description));
        box->setObjectName(QString::fromStdString(field));
        m_thresholds.push_back(box);
        addField(
            m_predicateForm,
            QString::fromStdString(p.name + ": " + p.feature + " " + logic::toString(p.comparison)),
            field, box);
    }
    m_gamma->setValue(experiment.learner.gamma);
    m_temperature->setValue(experiment.learner.temperature);
    if (m_learnerType->findText(QString::fromStdString(experiment.learner.type)) < 0)
        m_learnerType->addItem(QString::fromStdString(experiment.learner.type));
    m_learnerType->setCurrentText(QString::fromStdString(experiment.learner.type));
    m_calibrate->setChecked(experiment.learner.calibrateTemperature);
    m_ppoSteps->setValue(
        static_cast<int>(std::min<std::int64_t>(experiment.learner.ppo.steps, 100000000)));
    m_kl->setCurrentText(QString::fromStdString(toString(experiment.evaluation.kl)));
    m_score->setCurrentText(QString::fromStdString(toString(experiment.evaluation.score)));
    m_states->setCurrentText(QString::fromStdString(toString(experiment.evaluation.states)));
    m_weighted->setChecked(experiment.evaluation.weighted);
    m_threshold->setValue(experiment.evaluation.returnThreshold);
    m_starts->setValue(experiment.search.starts);
    m_seed->setValue(static_cast<int>(experiment.search.seed));
    m_maxSteps->setValue(experiment.search.maxSteps);
    m_extension->setValue(experiment.search.extensionSteps);
    m_expansion->setChecked(experiment.search.expansion);
    m_clauses->setChecked(experiment.search.clauses);
    m_unused->setChecked(experiment.search.unusedPredicates);
    m_strategy->setCurrentText(QString::fromStdString(toString(experiment.search.strategy)));
    fillOtherSettings(experiment);
}

void ExperimentPanel::fillOtherSettings(const Experiment& experiment)
{
    m_otherSettings->clear();
    m_settingItems.clear();
    const nlohmann::json all = toCompleteJson(experiment);
    for (const auto& [key, value] : all.items())
        if (key != "predicates" && key != "name")
            addSettingItems(nullptr, key, value);
    m_otherSettings->expandToDepth(0);
}

void ExperimentPanel::addSettingItems(QTreeWidgetItem* parent, const std::string& path,
                                      const nlohmann::json& value)
{
    if (m_errors.count(path))
        return; // edited in the form above
    const QString name = QString::fromStdString(path.substr(path.rfind('.') + 1));
    auto* item =
        parent ? new QTreeWidgetItem(parent, {name}) : new QTreeWidgetItem(m_otherSettings, {name});
    if (value.is_object()) {
        for (const auto& [key, child] : value.items())
            addSettingItems(item, path + "." + key, child);
        if (item->childCount() == 0)
            delete item;
        return;
    }
    item->setData(1, Qt::UserRole, QString::fromStdString(value.dump()));
    item->setToolTip(0, QString::fromStdString(path));
    if (value.is_boolean()) {
        item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
        item->setCheckState(1, value.get<bool>() ? Qt::Checked : Qt::Unchecked);
    } else {
        item->setText(
            1, QString::fromStdString(value.is_string() ? value.get<std::string>() : value.dump()));
        item->setFlags(item->flags() | Qt::ItemIsEditable);
    }
    m_settingItems[path] = item;
}

void ExperimentPanel::otherOverrides(std::vector<std::string>& out) const
{
    for (const auto& [path, item] : m_settingItems) {
        const auto loaded =
            nlohmann::json::parse(item->data(1, Qt::UserRole).toString().toStdString());
        const std::string text = loaded.is_boolean()
                                     ? (item->checkState(1) == Qt::Checked ? "true" : "false")
                                     : item->text(1).toStdString();
        // A string field takes the text as it is; any other is JSON, and what does not parse is
        // passed on as written, so the reader names the field and what it expected.
        const std::string value = loaded.is_string() ? nlohmann::json(text).dump() : text;
        const auto edited = nlohmann::json::parse(value, nullptr, false);
        if (edited.is_discarded() || edited != loaded)
            out.push_back(path + "=" + value);
    }
}

std::vector<std::string> ExperimentPanel::overrides() const
{
    std::vector<std::string> out;
    auto add = [&](const std::string& key, const std::string& value, bool changed) {
        if (changed)
            out.push_back(key + "=" + value);
    };
    // Predicate thresholds are array elements; rewrite the whole list when one changes.
    bool predicatesChanged = false;
    for (size_t i = 0; i < m_thresholds.size(); ++i)
        predicatesChanged =
            predicatesChanged ||
            m_thresholds[i]->value() != m_loaded.predicates[static_cast<int>(i)].threshold;
    if (predicatesChanged) {
        // Written as the experiment writes them, so that every other field (the comparison,
        // a description with quotes) comes back unchanged.
        nlohmann::json list = toJson(m_loaded).at("predicates");
        for (size_t i = 0; i < m_thresholds.size(); ++i)
            list[i]["threshold"] = m_thresholds[i]->value();
        out.push_back("predicates=" + list.dump());
    }
    add("learner.gamma", number(m_gamma->value()), m_gamma->value() != m_loaded.learner.gamma);
    add("learner.temperature", number(m_temperature->value()),
        m_temperature->value() != m_loaded.learner.temperature);
    add("learner.type", m_learnerType->currentText().toStdString(),
        m_learnerType->currentText().toStdString() != m_loaded.learner.type);
    add("learner.calibrate_temperature", m_calibrate->isChecked() ? "true" : "false",
        m_calibrate->isChecked() != m_loaded.learner.calibrateTemperature);
    add("learner.ppo.steps", std::to_string(m_ppoSteps->value()),
        m_ppoSteps->value() != m_loaded.learner.ppo.steps);
    add("evaluation.score", m_score->currentText().toStdString(),
        m_score->currentText().toStdString() != toString(m_loaded.evaluation.score));
    add("evaluation.kl", m_kl->currentText().toStdString(),
        m_kl->currentText().toStdString() != toString(m_loaded.evaluation.kl));
    add("evaluation.states", m_states->currentText().toStdString(),
        m_states->currentText().toStdString() != toString(m_loaded.evaluation.states));
    add("evaluation.weighted", m_weighted->isChecked() ? "true" : "false",
        m_weighted->isChecked() != m_loaded.evaluation.weighted);
    add("evaluation.return_threshold", number(m_threshold->value()),
        m_threshold->value() != m_loaded.evaluation.returnThreshold);
    add("search.starts", std::to_string(m_starts->value()),
        m_starts->value() != m_loaded.search.starts);
    add("search.seed", std::to_string(m_seed->value()),
        static_cast<std::uint64_t>(m_seed->value()) != m_loaded.search.seed);
    add("search.max_steps", std::to_string(m_maxSteps->value()),
        m_maxSteps->value() != m_loaded.search.maxSteps);
    add("search.extension_steps", std::to_string(m_extension->value()),
        m_extension->value() != m_loaded.search.extensionSteps);
    add("search.expansion", m_expansion->isChecked() ? "true" : "false",
        m_expansion->isChecked() != m_loaded.search.expansion);
    add("search.clauses", m_clauses->isChecked() ? "true" : "false",
        m_clauses->isChecked() != m_loaded.search.clauses);
    add("search.unused_predicates", m_unused->isChecked() ? "true" : "false",
        m_unused->isChecked() != m_loaded.search.unusedPredicates);
    add("search.strategy", m_strategy->currentText().toStdString(),
        m_strategy->currentText().toStdString() != toString(m_loaded.search.strategy));
    otherOverrides(out);
    return out;
}

void ExperimentPanel::clearErrors()
{
    for (auto& [field, label] : m_errors) {
        label->clear();
        label->hide();
    }
    for (auto& [path, item] : m_settingItems) {
        item->setData(1, Qt::ForegroundRole, {});
        item->setToolTip(1, {});
    }
    m_general->hide();
}

void ExperimentPanel::showError(const QString& message)
{
    clearErrors();
    // Core messages read "file: field: problem"; find the field among ours.
    for (auto& [field, label] : m_errors) {
        const QString needle = ": " + QString::fromStdString(field) + ":";
        const int at = message.indexOf(needle);
        if (at >= 0) {
            label->setText(message.mid(at + needle.size()).trimmed());
            label->show();
            return;
        }
    }
    // A field of the tree: marked there, and the message at the bottom.
    for (auto& [field, item] : m_settingItems) {
        const QString needle = ": " + QString::fromStdString(field) + ":";
        if (message.contains(needle)) {
            item->setData(1, Qt::ForegroundRole, QColor(0xd9, 0x30, 0x25));
            item->setToolTip(1, message.mid(message.indexOf(needle) + needle.size()).trimmed());
            m_otherSettings->scrollToItem(item);
            break;
        }
    }
    m_general->setText(message);
    m_general->show();
}

QString ExperimentPanel::errorFor(const std::string& field) const
{
    if (const auto item = m_settingItems.find(field); item != m_settingItems.end())
        return item->second->toolTip(1);
    auto it = m_errors.find(field);
    return it == m_errors.end() || it->second->isHidden() ? QString() : it->second->text();
}

} // namespace ltlens::gui
