#include "jobs_model.h"

#include "colormap.h"

#include <cmath>
#include <limits>

#include <QBrush>
#include <QColor>
#include <QDateTime>

namespace ltlens::widgets {

namespace {

QString runningKey(int start, const QString& spec)
{
    return QString::number(start) + '|' + spec;
}

bool isFinished(JobsModel::State s)
{
    return s != JobsModel::State::Queued && s != JobsModel::State::Running;
}

QString trainingText(const JobsModel::Job& job)
{
    const auto& t = *job.training;
    QString text = formatSteps(t.steps) + QStringLiteral(" / ") + formatSteps(t.totalSteps) +
                   QObject::tr(" steps");
    if (t.episodes > 0)
        text += QObject::tr(" · return %1").arg(t.meanEpisodeReturn, 0, 'g', 3);
    text += QObject::tr(" · entropy %1").arg(t.entropy, 0, 'g', 3);
    if (job.state == JobsModel::State::Running) {
        const double left = JobsModel::trainingSecondsLeft(job);
        if (std::isfinite(left))
            text += QObject::tr(" · ETA %1").arg(formatDuration(left));
    }
    return text;
}

} // namespace

JobsModel::JobsModel(QObject* parent)
    : QAbstractTableModel(parent)
{}

QString JobsModel::stateName(State state)
{
    switch (state) {
    case State::Queued:
        return tr("queued");
    case State::Running:
        return tr("running");
    case State::Done:
        return tr("done");
    case State::Cached:
        return tr("cached");
    case State::Failed:
        return tr("failed");
    case State::Cancelled:
        return tr("cancelled");
    }
    return {};
}

int JobsModel::rowOfSerial(long serial) const
{
    return static_cast<int>(static_cast<long>(m_jobs.size()) - 1 - (serial - m_dropped));
}

JobsModel::Job* JobsModel::jobOfSerial(long serial)
{
    const long stored = serial - m_dropped;
    if (stored < 0 || stored >= static_cast<long>(m_jobs.size()))
        return nullptr;
    return &m_jobs[static_cast<size_t>(stored)];
}

void JobsModel::changed(long serial)
{
    const int row = rowOfSerial(serial);
    emit dataChanged(index(row, 0), index(row, ColumnCount - 1));
}

long JobsModel::append(Job job)
{
    // Newest first: a new job is row 0.
    beginInsertRows({}, 0, 0);
    m_jobs.push_back(std::move(job));
    endInsertRows();
    trim();
    return m_dropped + static_cast<long>(m_jobs.size()) - 1;
}

void JobsModel::trim()
{
    // Drops the oldest finished jobs beyond the cap; an unfinished oldest job stops the trim, so
    // nothing still queued or running disappears.
    while (static_cast<int>(m_jobs.size()) > m_maxFinished && isFinished(m_jobs.front().state)) {
        const int last = static_cast<int>(m_jobs.size()) - 1;
        beginRemoveRows({}, last, last);
        if (m_jobs.front().onDemand)
            m_byId.erase(m_jobs.front().id);
        m_jobs.pop_front();
        ++m_dropped;
        endRemoveRows();
    }
}

void JobsModel::addQueued(int id, const QString& spec)
{
    Job job;
    job.id = id;
    job.onDemand = true;
    job.spec = spec;
    m_byId[id] = append(std::move(job));
}

void JobsModel::markRunning(int id)
{
    const auto it = m_byId.find(id);
    if (it == m_byId.end())
        return;
    if (Job* job = jobOfSerial(it->second); job && job->state == State::Queued) {
        job->state = State::Running;
        changed(it->second);
    }
}

void JobsModel::searchStarted(int start, const QString& spec)
{
    Job job;
    job.start = start;
    job.spec = spec;
    job.state = State::Running;
    m_running[runningKey(start, spec)] = append(std::move(job));
}

void JobsModel::finished(int id, int start, const search::CandidateEvaluation& e, bool cached)
{
    std::optional<long> serial;
    if (id >= 0) {
        if (const auto it = m_byId.find(id); it != m_byId.end())
            serial = it->second;
    } else {
        const QString key = runningKey(start, QString::fromStdString(e.spec));
        if (const auto it = m_running.find(key); it != m_running.end()) {
            serial = it->second;
            m_running.erase(it);
        }
    }
    Job* job = serial ? jobOfSerial(*serial) : nullptr;
    if (!job) {
        // Cache hits of a search never started a job; they are listed as cached.
        if (!cached)
            return;
        Job hit;
        hit.start = start;
        hit.spec = QString::fromStdString(e.spec);
        hit.state = State::Cached;
        hit.evaluation = e;
        append(std::move(hit));
        return;
    }
    job->state = cached ? State::Cached : State::Done;
    job->milliseconds = cached ? 0.0 : e.seconds * 1e3;
    job->evaluation = e;
    changed(*serial);
}

void JobsModel::trainingProgress(int start, const QString& spec, const learn::TrainProgress& p)
{
    const QString key = runningKey(start, spec);
    auto it = m_running.find(key);
    if (it == m_running.end()) {
        searchStarted(start, spec);
        it = m_running.find(key);
    }
    updateTraining(it->second, p);
}

void JobsModel::jobTrainingProgress(int id, const learn::TrainProgress& p)
{
    if (const auto it = m_byId.find(id); it != m_byId.end())
        updateTraining(it->second, p);
}

void JobsModel::updateTraining(long serial, const learn::TrainProgress& p)
{
    Job* job = jobOfSerial(serial);
    if (!job || isFinished(job->state))
        return;
    const qint64 now = QDateTime::currentMSecsSinceEpoch();
    if (!job->training || p.steps < job->training->steps) {
        // A new training in the row (the next replicate starts from zero steps).
        job->firstReportedSteps = p.steps;
        job->firstReportMs = now;
        job->liveCurve.clear();
    }
    job->training = p;
    job->lastReportMs = now;
    // Before its first finished episode a training has no mean return to plot.
    if (p.episodes > 0)
        job->liveCurve.emplace_back(static_cast<double>(p.steps), p.meanEpisodeReturn);
    changed(serial);
}

double JobsModel::trainingSecondsLeft(const Job& job)
{
    if (!job.training)
        return std::numeric_limits<double>::quiet_NaN();
    const double done = static_cast<double>(job.training->steps - job.firstReportedSteps);
    const double seconds = static_cast<double>(job.lastReportMs - job.firstReportMs) / 1e3;
    if (done <= 0.0 || seconds <= 0.0)
        return std::numeric_limits<double>::quiet_NaN();
    const double left = static_cast<double>(job.training->totalSteps - job.training->steps);
    return std::max(0.0, left) * seconds / done;
}

void JobsModel::failed(int id, const QString& message)
{
    const auto it = m_byId.find(id);
    if (it == m_byId.end())
        return;
    if (Job* job = jobOfSerial(it->second)) {
        job->state = State::Failed;
        job->message = message;
        changed(it->second);
    }
}

void JobsModel::cancelled(int id)
{
    const auto it = m_byId.find(id);
    if (it == m_byId.end())
        return;
    if (Job* job = jobOfSerial(it->second); job && !isFinished(job->state)) {
        job->state = State::Cancelled;
        changed(it->second);
    }
}

void JobsModel::failUnfinished(const QString& message)
{
    const auto unfinished = [&](size_t k) {
        return !isFinished(m_jobs[k].state) && !m_jobs[k].onDemand;
    };
    bool named = false;
    bool any = false;
    for (size_t k = 0; k < m_jobs.size(); ++k) {
        named = named || (unfinished(k) && message.contains(m_jobs[k].spec));
        any = any || unfinished(k);
    }
    if (!any) {
        // The work that failed had no row (a breakdown, the run's set-up): it gets one, so that
        // its traceback is in the panel too.
        Job job;
        job.spec = message.section('\n', 0, 0);
        job.state = State::Failed;
        job.message = message;
        append(std::move(job));
        return;
    }
    for (size_t k = 0; k < m_jobs.size(); ++k)
        if (unfinished(k) && (!named || message.contains(m_jobs[k].spec))) {
            m_jobs[k].state = State::Failed;
            m_jobs[k].message = message;
            changed(m_dropped + static_cast<long>(k));
        }
}

void JobsModel::cancelUnfinished()
{
    for (size_t k = 0; k < m_jobs.size(); ++k)
        if (!isFinished(m_jobs[k].state) && !m_jobs[k].onDemand) {
            m_jobs[k].state = State::Cancelled;
            changed(m_dropped + static_cast<long>(k));
        }
    m_running.clear();
}

void JobsModel::clear()
{
    beginResetModel();
    m_jobs.clear();
    m_byId.clear();
    m_running.clear();
    m_dropped = 0;
    endResetModel();
}

const JobsModel::Job* JobsModel::at(int row) const
{
    if (row < 0 || row >= static_cast<int>(m_jobs.size()))
        return nullptr;
    return &m_jobs[m_jobs.size() - 1 - static_cast<size_t>(row)];
}

int JobsModel::count(State state) const
{
    int n = 0;
    for (const auto& j : m_jobs)
        n += j.state == state ? 1 : 0;
    return n;
}

int JobsModel::rowCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : static_cast<int>(m_jobs.size());
}

int JobsModel::columnCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : ColumnCount;
}

QVariant JobsModel::data(const QModelIndex& index, int role) const
{
    const Job* job = at(index.row());
    if (!job)
        return {};
    if (role == ProgressRole) {
        switch (job->state) {
        case State::Queued:
            return 0;
        case State::Running:
            if (job->training && job->training->totalSteps > 0)
                return static_cast<int>(100 * job->training->steps / job->training->totalSteps);
            return -1; // busy
        default:
            return 100;
        }
    }
    if (role == StateRole)
        return static_cast<int>(job->state);
    if (role == CancellableRole)
        return job->onDemand && !isFinished(job->state);
    if (role == Qt::ToolTipRole) {
        if (job->state == State::Failed)
            return job->message;
        if (!job->onDemand && !isFinished(job->state))
            return tr("Part of the running search: cancel the run to stop it");
        return job->spec;
    }
    if (role == Qt::ForegroundRole && job->state == State::Failed)
        return QBrush(QColor(0xd9, 0x30, 0x25));
    if (role == Qt::TextAlignmentRole &&
        (index.column() == Milliseconds || index.column() == Sweeps || index.column() == Start))
        return int(Qt::AlignRight | Qt::AlignVCenter);
    if (role != Qt::DisplayRole)
        return {};
    switch (index.column()) {
    case StateColumn:
        return stateName(job->state);
    case Kind:
        return job->onDemand ? tr("on demand") : tr("search");
    case Start:
        return job->start >= 0 ? QVariant(job->start + 1) : QVariant(QStringLiteral("–"));
    case Candidate:
        return job->spec;
    case Training:
        return job->training ? QVariant(trainingText(*job)) : QVariant();
    case Milliseconds:
        return job->state == State::Done ? QVariant(QString::number(job->milliseconds, 'f', 1))
                                         : QVariant();
    case Sweeps:
        return job->evaluation && job->state == State::Done ? QVariant(job->evaluation->sweeps)
                                                            : QVariant();
    default:
        return {};
    }
}

QVariant JobsModel::headerData(int section, Qt::Orientation orientation, int role) const
{
    if (orientation != Qt::Horizontal || role != Qt::DisplayRole)
        return {};
    switch (section) {
    case StateColumn:
        return tr("State");
    case Kind:
        return tr("Kind");
    case Start:
        return tr("Start");
    case Candidate:
        return tr("Candidate");
    case Training:
        return tr("Training");
    case Milliseconds:
        return tr("ms");
    case Sweeps:
        return tr("Sweeps");
    default:
        return {};
    }
}

} // namespace ltlens::widgets
