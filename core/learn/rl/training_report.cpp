#include "training_report.h"

namespace ltlens::learn {

namespace {

const ProgressCallback kNoReport;
thread_local const ProgressCallback* t_report = &kNoReport;

} // namespace

TrainingReportScope::TrainingReportScope(ProgressCallback report)
    : m_report(std::move(report))
    , m_outer(t_report)
{
    t_report = &m_report;
}

TrainingReportScope::~TrainingReportScope()
{
    t_report = m_outer;
}

const ProgressCallback& currentTrainingReport()
{
    return *t_report;
}

} // namespace ltlens::learn
