#pragma once

#include "logic/explanation.h"
#include "logic/space.h"
#include "search/evaluation.h"
#include "search/local_search.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <QObject>

namespace ltlens::gui {

// What the explorer's views show, in one place (as Tiled's MapDocument): the space and
// predicate names of the open experiment or stored run, its target, the evaluations as they
// come, the searches' steps and the selected candidate. The window and the controller's signals
// change it; the lattice, the search tree, the results and the inspector subscribe to its
// signals instead of being told one by one.
class RunDocument : public QObject {
    Q_OBJECT
public:
    // Everything a view needs to start over.
    struct Frame {
        std::shared_ptr<const logic::ExplanationSpace> space;
        std::vector<std::string> names;
        std::optional<logic::CanonicalKey> target;
        double nearTieTolerance = 0.01;
        bool rankByReplicateMean = false; // a race ranks by its replicates' mean wKL
    };

    explicit RunDocument(QObject* parent = nullptr);

    // A new experiment or stored run: the views clear and take the frame; the selection ends.
    void reset(Frame frame);
    const Frame& frame() const { return m_frame; }

    void addEvaluation(const search::CandidateEvaluation& e);
    void addStep(int start, const search::StepRecord& step,
                 const std::vector<search::CandidateEvaluation>& candidates);
    // A new search over the same experiment: its trees and paths start over.
    void clearSearches();

    void select(const logic::Explanation& candidate);
    const std::optional<logic::Explanation>& selected() const { return m_selected; }
    std::optional<logic::CanonicalKey> selectedKey() const;

signals:
    void wasReset(const ltlens::gui::RunDocument::Frame& frame);
    void evaluationAdded(const ltlens::search::CandidateEvaluation& e);
    void stepAdded(int start, const ltlens::search::StepRecord& step,
                   const std::vector<ltlens::search::CandidateEvaluation>& candidates);
    void searchesCleared();
    void selectionChanged(const ltlens::logic::Explanation& candidate);

private:
    Frame m_frame;
    std::optional<logic::Explanation> m_selected;
};

} // namespace ltlens::gui
