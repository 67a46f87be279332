#pragma once

#include "search/evaluation.h"
#include "search/plausible_set.h"

#include <optional>
#include <unordered_map>
#include <vector>

#include <QAbstractTableModel>

namespace ltlens::widgets {

// Every evaluated candidate, ranked by the model's sort (the view sorts through a proxy).
class ResultsTableModel : public QAbstractTableModel {
    Q_OBJECT
public:
    enum Column {
        Rank,
        Formula,
        Wkl,
        Replicates, // the replicates' mean wKL +- standard error (count), with several
        Plausible,
        Return,
        Goal,
        Fidelity, // how often the target's episodes satisfy the formula
        Filter,
        Entropy,
        Seconds,
        ColumnCount
    };
    enum Role { KeyRole = Qt::UserRole + 1, SortRole };

    explicit ResultsTableModel(QObject* parent = nullptr);
    void setNames(std::vector<std::string> names);
    void setTarget(std::optional<logic::CanonicalKey> target);
    // The relative near-tie band of the experiment (evaluation.near_tie_tolerance), which is the
    // plausible set for candidates trained once.
    void setNearTieTolerance(double tolerance);
    // Ranks by the replicates' mean wKL, as a race's answer is chosen (search::AnswerScore);
    // otherwise by the wKL each row carries.
    void setRankByReplicateMean(bool byMean);
    // Adds or updates one candidate (cheap: one row insert or change).
    void upsert(const search::CandidateEvaluation& e);
    void clear();
    const search::CandidateEvaluation* at(int row) const;
    std::optional<int> rowOf(const logic::CanonicalKey& key) const;
    // Rank among evaluated candidates that passed the filter (1 = best); 0 when filtered out.
    int rankOf(const logic::CanonicalKey& key) const;
    // The candidates not significantly worse than the best (search::PlausibleSet), recomputed
    // after changes when asked for.
    const search::PlausibleSet& plausible() const;

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;

private:
    QString replicatesText(const search::CandidateEvaluation& e) const;
    QString toolTip(const search::CandidateEvaluation& e, int column, bool target) const;

    std::vector<search::CandidateEvaluation> m_rows;
    std::unordered_map<logic::CanonicalKey, int, logic::CanonicalKeyHash> m_index;
    std::vector<std::string> m_names;
    std::optional<logic::CanonicalKey> m_target;
    double m_nearTieTolerance = 0.01;
    bool m_rankByMean = false;
    bool m_byGap = false; // the Wkl column holds the optimality gap (evaluation.score)
    mutable std::optional<search::PlausibleSet> m_plausible;
};

} // namespace ltlens::widgets
