#include "run_document.h"

namespace ltlens::gui {

RunDocument::RunDocument(QObject* parent)
    : QObject(parent)
{}

void RunDocument::reset(Frame frame)
{
    m_frame = std::move(frame);
    m_selected.reset();
    emit wasReset(m_frame);
}

void RunDocument::addEvaluation(const search::CandidateEvaluation& e)
{
    emit evaluationAdded(e);
}

void RunDocument::addStep(int start, const search::StepRecord& step,
                          const std::vector<search::CandidateEvaluation>& candidates)
{
    emit stepAdded(start, step, candidates);
}

void RunDocument::clearSearches()
{
    emit searchesCleared();
}

void RunDocument::select(const logic::Explanation& candidate)
{
    m_selected = candidate;
    emit selectionChanged(candidate);
}

std::optional<logic::CanonicalKey> RunDocument::selectedKey() const
{
    if (!m_selected)
        return std::nullopt;
    return logic::canonicalKey(*m_selected);
}

} // namespace ltlens::gui
