#include "train_target_dialog.h"

#include "colormap.h"
#include "distribution_view.h"
#include "logic/parser.h"
#include "ltlens/environment.h"
#include "util/atomic_file.h"
#include "util/errors.h"

#include <climits>
#include <cmath>

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <qcustomplot.h>

namespace ltlens::gui {

namespace {

constexpr auto kDrawInterval = std::chrono::milliseconds(250);

bool exactEnvironment(const Experiment& ex)
{
    return ex.environment.exact();
}

QString ownReward(const Experiment& ex)
{
    return exactEnvironment(ex) ? QString()
                                : QString::fromStdString(ex.environment.simulator->rewardName());
}

} // namespace

TrainTargetDialog::TrainTargetDialog(const Experiment& experiment, const QString& spec,
                                     QWidget* parent)
    : QDialog(parent)
    , m_experiment(experiment)
    , m_target(new QComboBox(this))
    , m_spec(new QLineEdit(spec, this))
    , m_learner(new QComboBox(this))
    , m_seed(new QSpinBox(this))
    , m_steps(new QSpinBox(this))
    , m_format(new QComboBox(this))
    , m_output(new QLineEdit(this))
    , m_progress(new QProgressBar(this))
    , m_curve(new QCustomPlot(this))
    , m_status(new QLabel(this))
    , m_train(new QPushButton(tr("Train"), this))
    , m_open(new QPushButton(tr("Open as target policy"), this))
    , m_buttons(new QDialogButtonBox(QDialogButtonBox::Close, this))
{
    setObjectName(QStringLiteral("trainTarget"));
    setWindowTitle(tr("Train target — %1").arg(QString::fromStdString(experiment.name)));
    m_target->addItem(tr("a formula"), 0);
    if (const QString reward = ownReward(experiment); !reward.isEmpty())
        m_target->addItem(tr("the environment's own reward (%1)").arg(reward), 1);
    m_spec->setObjectName(QStringLiteral("spec"));
    m_spec->setPlaceholderText(tr("F(...) & G(...)"));
    m_spec->setCursorPosition(0);
    if (exactEnvironment(experiment))
        m_learner->addItem(QStringLiteral("soft-vi"));
    m_learner->addItems({QStringLiteral("ppo"), QStringLiteral("sac")});
    m_learner->setCurrentText(QString::fromStdString(experiment.learner.type));
    m_seed->setRange(0, INT_MAX);
    m_seed->setValue(static_cast<int>(std::min<std::uint64_t>(experiment.learner.seed, INT_MAX)));
    m_steps->setRange(1000, INT_MAX);
    m_steps->setSingleStep(100000);
    m_steps->setGroupSeparatorShown(true);
    m_format->addItem(tr("weights only (.ltp): no code, safe to share"), 0);
    m_format->addItem(tr("TorchScript (.pt): Python's torch.jit.load reads it"), 1);
    m_output->setObjectName(QStringLiteral("output"));
    m_output->setText(QDir::current().filePath(QString::fromStdString(experiment.name) +
                                               QStringLiteral("-target.ltp")));
    auto* browse = new QPushButton(tr("Browse…"), this);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString f =
            QFileDialog::getSaveFileName(this, tr("Write the target policy to"), m_output->text(),
                                         tr("Policies (*.ltp *.pt);;All files (*)"));
        if (!f.isEmpty())
            m_output->setText(f);
    });
    auto* outputRow = new QHBoxLayout;
    outputRow->addWidget(m_output, 1);
    outputRow->addWidget(browse);

    auto* form = new QFormLayout;
    form->addRow(tr("Train for"), m_target);
    form->addRow(tr("Formula"), m_spec);
    form->addRow(tr("Learner"), m_learner);
    form->addRow(tr("Seed"), m_seed);
    form->addRow(tr("Environment steps"), m_steps);
    form->addRow(tr("Format"), m_format);
    form->addRow(tr("Write to"), outputRow);

    m_progress->setRange(0, 1000);
    m_progress->setValue(0);
    m_curve->setMinimumSize(480, 220);
    m_curve->addGraph();
    m_curve->graph(0)->setPen(QPen(palette().color(QPalette::Highlight), 1.5));
    widgets::stylePlot(m_curve);
    m_status->setObjectName(QStringLiteral("status"));
    m_status->setWordWrap(true);
    m_status->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_open->setEnabled(false);
    m_buttons->addButton(m_train, QDialogButtonBox::ActionRole);
    m_buttons->addButton(m_open, QDialogButtonBox::ActionRole);
    m_train->setDefault(true);

    auto* layout = new QVBoxLayout(this);
    layout->addLayout(form);
    layout->addWidget(m_progress);
    layout->addWidget(m_curve, 1);
    layout->addWidget(m_status);
    layout->addWidget(m_buttons);

    connect(m_train, &QPushButton::clicked, this, [this] {
        if (isTraining()) {
            stopTraining();
            setBusy(false);
            setStatus(tr("Cancelled; nothing was written."));
        } else {
            start();
        }
    });
    connect(m_open, &QPushButton::clicked, this, [this] { emit openAsTarget(m_written); });
    connect(m_buttons, &QDialogButtonBox::rejected, this, &TrainTargetDialog::reject);
    connect(m_target, &QComboBox::currentIndexChanged, this, &TrainTargetDialog::updateFields);
    connect(m_learner, &QComboBox::currentTextChanged, this, &TrainTargetDialog::updateFields);
    updateFields();
    setStatus(tr("Trains a policy for the formula on %1 and writes it as a policy file.")
                  .arg(QString::fromStdString(experiment.environment.name())));
}

TrainTargetDialog::~TrainTargetDialog()
{
    stopTraining();
}

void TrainTargetDialog::setSpec(const QString& spec)
{
    m_target->setCurrentIndex(0);
    m_spec->setText(spec);
    m_spec->setCursorPosition(0);
}

void TrainTargetDialog::setOutput(const QString& file)
{
    m_output->setText(file);
}

void TrainTargetDialog::setLearner(const QString& type)
{
    m_learner->setCurrentText(type);
}

void TrainTargetDialog::setSteps(int steps)
{
    m_steps->setValue(steps);
}

QString TrainTargetDialog::status() const
{
    return m_status->text();
}

int TrainTargetDialog::curvePoints() const
{
    return m_curve->graph(0)->dataCount();
}

void TrainTargetDialog::updateFields()
{
    const bool formula = m_target->currentData().toInt() == 0;
    m_spec->setEnabled(formula && !isTraining());
    const QString learner = m_learner->currentText();
    const bool rl = learner != QStringLiteral("soft-vi");
    m_steps->setEnabled(rl && !isTraining());
    m_seed->setEnabled(rl && !isTraining());
    const auto& l = m_experiment.learner;
    const std::int64_t steps = learner == QStringLiteral("sac") ? l.sac.steps : l.ppo.steps;
    m_steps->setValue(static_cast<int>(std::min<std::int64_t>(steps, INT_MAX)));
}

void TrainTargetDialog::setBusy(bool busy)
{
    for (QWidget* w : std::initializer_list<QWidget*>{m_target, m_learner, m_format, m_output})
        w->setEnabled(!busy);
    m_train->setText(busy ? tr("Stop") : tr("Train"));
    if (!busy)
        updateFields();
    else
        for (QWidget* w : std::initializer_list<QWidget*>{m_spec, m_seed, m_steps})
            w->setEnabled(false);
}

void TrainTargetDialog::setStatus(const QString& text, bool error)
{
    m_status->setText(text);
    m_status->setStyleSheet(error ? QStringLiteral("color: #c0392b") : QString());
}

bool TrainTargetDialog::start()
{
    if (isTraining())
        return false;
    stopTraining(); // joins a finished thread
    Experiment ex = m_experiment;
    const std::string learner = m_learner->currentText().toStdString();
    ex.learner.type = learner;
    ex.learner.seed = static_cast<std::uint64_t>(m_seed->value());
    if (learner == "ppo")
        ex.learner.ppo.steps = m_steps->value();
    if (learner == "sac")
        ex.learner.sac.steps = m_steps->value();
    std::optional<logic::Explanation> spec;
    if (m_target->currentData().toInt() == 0) {
        try {
            spec = logic::parseExplanation(m_spec->text().toStdString(), ex.predicates);
        } catch (const logic::ParseError& e) {
            setStatus(tr("Formula: %1").arg(QString::fromUtf8(e.what())), true);
            return false;
        }
        if (!spec->isValid()) {
            setStatus(tr("Formula: each part needs at least one predicate"), true);
            return false;
        }
    }
    const QString file = m_output->text().trimmed();
    if (file.isEmpty()) {
        setStatus(tr("Write to: give the file to write"), true);
        return false;
    }
    try {
        requireWritableFile(file.toStdString(), "Write to");
    } catch (const InputError& e) {
        setStatus(QString::fromUtf8(e.what()), true);
        return false;
    }
    const auto format = m_format->currentData().toInt() == 1
                            ? policy::TorchScriptPolicy::Format::TorchScript
                            : policy::TorchScriptPolicy::Format::WeightsOnly;
    m_live.clear();
    m_curve->graph(0)->data()->clear();
    m_curve->replot();
    m_progress->setValue(0);
    m_open->setEnabled(false);
    m_written.clear();
    m_done = false;
    setBusy(true);
    setStatus(tr("Training…"));
    m_thread = std::jthread([this, ex, spec, file, format](std::stop_token stop) {
        const auto begin = std::chrono::steady_clock::now();
        auto lastPost = begin - kDrawInterval;
        const auto progress = [this, &lastPost](const learn::TrainProgress& p) {
            const auto now = std::chrono::steady_clock::now();
            if (now - lastPost < kDrawInterval && p.steps < p.totalSteps)
                return;
            lastPost = now;
            QMetaObject::invokeMethod(
                this, [this, p] { onProgress(p); }, Qt::QueuedConnection);
        };
        try {
            const auto trained = search::trainTarget(ex, spec, progress, stop);
            if (stop.stop_requested() || trained.stats.cancelled)
                return; // the dialog said so already
            search::saveTargetAtomically(trained, file.toStdString(), format);
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
            QMetaObject::invokeMethod(
                this, [this, trained, seconds] { onTrained(trained, seconds); },
                Qt::QueuedConnection);
        } catch (const std::exception& e) {
            if (stop.stop_requested())
                return;
            QMetaObject::invokeMethod(
                this, [this, message = QString::fromUtf8(e.what())] { onFailed(message); },
                Qt::QueuedConnection);
        }
    });
    return true;
}

void TrainTargetDialog::onProgress(const learn::TrainProgress& p)
{
    if (m_done)
        return;
    m_live.push_back(p);
    if (p.totalSteps > 0)
        m_progress->setValue(static_cast<int>(1000.0 * static_cast<double>(p.steps) /
                                              static_cast<double>(p.totalSteps)));
    QString text = tr("Training: %1 / %2 steps")
                       .arg(widgets::formatSteps(p.steps), widgets::formatSteps(p.totalSteps));
    if (p.episodes > 0)
        text += tr(" · return %1").arg(p.meanEpisodeReturn, 0, 'g', 3);
    text += tr(" · entropy %1").arg(p.entropy, 0, 'g', 3);
    setStatus(text);
    showCurve(m_live, false);
}

void TrainTargetDialog::showCurve(const std::vector<learn::TrainProgress>& curve, bool sweeps)
{
    QVector<double> x;
    QVector<double> y;
    for (const auto& p : curve) {
        if (!sweeps && p.episodes == 0)
            continue; // no finished episode yet: no return to draw
        x.push_back(sweeps ? static_cast<double>(p.steps) : static_cast<double>(p.steps) / 1e3);
        y.push_back(sweeps ? std::max(p.valueLoss, 1e-300) : p.meanEpisodeReturn);
    }
    m_curve->xAxis->setLabel(sweeps ? tr("sweep") : tr("environment steps (thousands)"));
    m_curve->yAxis->setLabel(sweeps ? tr("Bellman residual") : tr("mean episode return"));
    m_curve->yAxis->setScaleType(sweeps ? QCPAxis::stLogarithmic : QCPAxis::stLinear);
    if (sweeps)
        m_curve->yAxis->setTicker(QSharedPointer<QCPAxisTickerLog>(new QCPAxisTickerLog));
    else
        m_curve->yAxis->setTicker(QSharedPointer<QCPAxisTicker>(new QCPAxisTicker));
    m_curve->graph(0)->setData(x, y, true);
    m_curve->rescaleAxes();
    m_curve->replot(QCustomPlot::rpQueuedReplot);
}

void TrainTargetDialog::onTrained(const search::TrainedTarget& target, double seconds)
{
    stopTraining();
    setBusy(false);
    m_progress->setValue(1000);
    showCurve(target.stats.curve, !target.rl);
    m_written = m_output->text().trimmed();
    m_open->setEnabled(true);
    QString figures = tr("mean return %1").arg(target.expectedReturn, 0, 'g', 4);
    if (!std::isnan(target.goalProbability))
        figures += tr(", P(goal) %1, P(trap) %2")
                       .arg(target.goalProbability, 0, 'g', 4)
                       .arg(target.trapProbability, 0, 'g', 4);
    figures += target.exact ? tr(" (exact)") : tr(" (%n episodes)", nullptr, target.episodes);
    const QString took =
        seconds < 10.0 ? tr("%1 s").arg(seconds, 0, 'f', 1) : widgets::formatDuration(seconds);
    setStatus(tr("Trained %1 in %2: %3. Wrote %4.")
                  .arg(QString::fromStdString(target.trainedFor), took, figures, m_written));
    emit trained(m_written);
}

void TrainTargetDialog::onFailed(const QString& message)
{
    stopTraining();
    setBusy(false);
    setStatus(message, true);
}

void TrainTargetDialog::stopTraining()
{
    m_done = true;
    if (m_thread.joinable()) {
        m_thread.request_stop();
        m_thread.join();
    }
}

void TrainTargetDialog::reject()
{
    stopTraining();
    QDialog::reject();
}

} // namespace ltlens::gui
