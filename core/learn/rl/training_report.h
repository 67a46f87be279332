#pragma once

#include "rl_config.h"

namespace ltlens::learn {

// Where the trainings on this thread report their progress while they run (the explorer's live
// job rows). Evaluators are reached through one interface from the worker pool's threads, and a
// learner trains on the thread that called it, so a reporter installed for a job reaches every
// training of that job without a callback parameter on each Evaluator and plugin. Scopes nest:
// the innermost reports, and leaving it restores the one around it.
class TrainingReportScope {
public:
    explicit TrainingReportScope(ProgressCallback report);
    ~TrainingReportScope();
    TrainingReportScope(const TrainingReportScope&) = delete;
    TrainingReportScope& operator=(const TrainingReportScope&) = delete;

private:
    ProgressCallback m_report;
    const ProgressCallback* m_outer;
};

// The reporter of the job on this thread; an empty callback when there is none.
const ProgressCallback& currentTrainingReport();

} // namespace ltlens::learn
