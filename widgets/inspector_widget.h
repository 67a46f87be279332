#pragma once

#include "logic/explanation.h"
#include "logic/predicate.h"
#include "search/evaluation.h"

#include <functional>
#include <optional>

#include <QLineEdit>
#include <QWidget>

class QCompleter;
class QLabel;
class QListWidget;
class QPushButton;

namespace ltlens::widgets {

class FspaView;

// A line edit that completes predicate names and operator words at the cursor.
class FormulaEdit : public QLineEdit {
    Q_OBJECT
public:
    explicit FormulaEdit(QWidget* parent = nullptr);
    void setWords(const QStringList& words);
    QCompleter* completer() const { return m_completer; }

private:
    void updateCompletion();
    void insertCompletion(const QString& word);
    QCompleter* m_completer;
};

using EvaluationLookup =
    std::function<std::optional<search::CandidateEvaluation>(const logic::CanonicalKey&)>;

// Type or pick a formula; see it in Unicode, English and as an automaton; its numbers, rank and
// neighbours (click to inspect one).
class InspectorWidget : public QWidget {
    Q_OBJECT
public:
    explicit InspectorWidget(QWidget* parent = nullptr);
    void setContext(const logic::PredicateSet& predicates, const logic::SpaceOptions& options,
                    EvaluationLookup lookup);
    // Shows e; its numbers when it has been evaluated (rank 0: filtered out or unknown).
    void showCandidate(const logic::Explanation& e, int rank);
    // Parses the text in the edit; on error shows it in place and returns nothing.
    std::optional<logic::Explanation> parseInput();
    std::optional<logic::Explanation> current() const { return m_current; }
    void refresh(int rank);
    FormulaEdit* edit() const { return m_edit; }
    QString errorText() const;
    // The numbers of the candidate shown, as rich text.
    QString numbersText() const;
    QListWidget* neighbours() const { return m_neighbours; }

signals:
    void evaluateRequested(const ltlens::logic::Explanation& e);
    void candidateActivated(const ltlens::logic::Explanation& e);

private:
    void showError(const QString& text, int column);

    logic::PredicateSet m_predicates;
    logic::SpaceOptions m_options;
    EvaluationLookup m_lookup;
    std::optional<logic::Explanation> m_current;
    std::vector<logic::Explanation> m_neighbourList;
    FormulaEdit* m_edit;
    QLabel* m_error;
    QLabel* m_unicode;
    QLabel* m_english;
    QLabel* m_numbers;
    FspaView* m_fspa;
    QListWidget* m_neighbours;
    QPushButton* m_evaluate;
};

} // namespace ltlens::widgets
