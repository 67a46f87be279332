#pragma once

#include "learn/rl/rl_config.h"
#include "search/evaluation.h"

#include <deque>
#include <optional>
#include <unordered_map>
#include <vector>

#include <QAbstractTableModel>
#include <QString>

namespace ltlens::widgets {

// The evaluations since the window opened, as jobs: queued, running, done, cached, failed or
// cancelled. Search jobs are identified by (start, spec); on-demand jobs by the id the controller
// gave them. Old finished rows are dropped beyond a cap so a long exhaustive run stays cheap to
// show.
class JobsModel : public QAbstractTableModel {
    Q_OBJECT
public:
    enum class State { Queued, Running, Done, Cached, Failed, Cancelled };
    enum Column {
        StateColumn,
        Kind,
        Start,
        Candidate,
        Training,
        Milliseconds,
        Sweeps,
        ColumnCount
    };
    enum Role { ProgressRole = Qt::UserRole + 1, StateRole, CancellableRole };

    struct Job {
        int id = 0;
        bool onDemand = false; // queued by the user (cancellable one by one)
        int start = -1;        // search start, -1 for on-demand work
        QString spec;
        State state = State::Queued;
        double milliseconds = 0.0;
        QString message; // why it failed
        std::optional<search::CandidateEvaluation> evaluation;
        // An RL training while it runs: its newest curve point and the curve so far.
        std::optional<learn::TrainProgress> training;
        // (steps, mean episode return) from the first finished episode on
        std::vector<std::pair<double, double>> liveCurve;
        std::int64_t firstReportedSteps = 0;
        qint64 firstReportMs = 0; // QDateTime::currentMSecsSinceEpoch at the first point
        qint64 lastReportMs = 0;
    };

    explicit JobsModel(QObject* parent = nullptr);

    void setMaxFinishedRows(int rows) { m_maxFinished = rows; }
    // On-demand work the controller queued under `id`.
    void addQueued(int id, const QString& spec);
    void markRunning(int id);
    // A search evaluation that began on a worker.
    void searchStarted(int start, const QString& spec);
    // Finishes the matching running row (search) or the on-demand row `id` (-1: none).
    void finished(int id, int start, const search::CandidateEvaluation& e, bool cached);
    // A point of the learning curve of a running training (`start` -1: a race's or on-demand
    // training). A training no row was started for gets one.
    void trainingProgress(int start, const QString& spec, const learn::TrainProgress& p);
    // The same for the on-demand job `id`.
    void jobTrainingProgress(int id, const learn::TrainProgress& p);
    // Seconds until the training in `job` reaches its total steps, from its rate since its first
    // point; NaN before two points.
    static double trainingSecondsLeft(const Job& job);
    void failed(int id, const QString& message);
    void cancelled(int id);
    // The user's code failed: the run's unfinished rows whose formula the message names (all of
    // them when it names none) become failed, with the message and traceback as tooltip; with no
    // unfinished row, a failed row of its own holds them.
    void failUnfinished(const QString& message);
    // Every unfinished row becomes cancelled (the run was cancelled or finished).
    void cancelUnfinished();
    void clear();

    const Job* at(int row) const;
    int count(State state) const;

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;

    static QString stateName(State state);

private:
    // The view shows the newest job first; jobs are stored oldest first so appends are cheap,
    // and every job keeps its serial number (position since the last clear) while old rows are
    // dropped from the front.
    int rowOfSerial(long serial) const;
    Job* jobOfSerial(long serial);
    void changed(long serial);
    void updateTraining(long serial, const learn::TrainProgress& p);
    long append(Job job);
    void trim();

    std::deque<Job> m_jobs;
    long m_dropped = 0;                          // serial number of m_jobs.front()
    std::unordered_map<int, long> m_byId;        // on-demand id -> serial
    std::unordered_map<QString, long> m_running; // "start|spec" of running search jobs -> serial
    int m_maxFinished = 2000;
};

} // namespace ltlens::widgets
