#pragma once

#include "search/evaluation.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <QAbstractTableModel>
#include <QSortFilterProxyModel>

namespace ltlens::widgets {

// The evaluated states of one candidate: weight, KL, contribution w*KL and the predicates'
// robustness at the state.
class StatesTableModel : public QAbstractTableModel {
    Q_OBJECT
public:
    enum Role { SortRole = Qt::UserRole + 1 };
    static constexpr int kFixedColumns = 4; // state, weight, KL, contribution

    explicit StatesTableModel(QObject* parent = nullptr);
    // Describes an environment state in a few words; called only for rows being shown.
    using Describe = std::function<QString(int state)>;
    // Robustness of predicate i at a state (> 0: it holds).
    using Robustness = std::function<double(int state, int predicate)>;

    void setBreakdown(std::shared_ptr<const search::StateBreakdown> breakdown, Describe describe,
                      Robustness robustness, std::vector<std::string> predicateNames);
    void clear();
    const search::StateBreakdown* breakdown() const { return m_breakdown.get(); }
    // The number a column sorts by (column 0: the state index).
    double value(int row, int column) const;

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;

private:
    std::shared_ptr<const search::StateBreakdown> m_breakdown;
    Describe m_describe;
    Robustness m_robustness;
    std::vector<std::string> m_names;
};

// Sorts StatesTableModel rows by their numbers directly: with 18k states a sort through
// QVariant comparisons takes tens of milliseconds on the GUI thread.
class StatesSortProxy : public QSortFilterProxyModel {
    Q_OBJECT
public:
    using QSortFilterProxyModel::QSortFilterProxyModel;

protected:
    bool lessThan(const QModelIndex& left, const QModelIndex& right) const override;
};

} // namespace ltlens::widgets
