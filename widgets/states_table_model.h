#pragma once

#include "search/evaluation.h"

#include <memory>
#include <string>
#include <vector>

#include <QAbstractTableModel>

namespace ltlens::widgets {

// The evaluated states of one candidate: weight, KL, contribution w*KL and the predicates'
// robustness at the state.
class StatesTableModel : public QAbstractTableModel {
    Q_OBJECT
public:
    enum Role { SortRole = Qt::UserRole + 1 };
    static constexpr int kFixedColumns = 4; // state, weight, KL, contribution

    explicit StatesTableModel(QObject* parent = nullptr);
    // captions[i] and robustness[i] describe breakdown->states[i].
    void setBreakdown(std::shared_ptr<const search::StateBreakdown> breakdown,
                      std::vector<QString> captions, std::vector<std::vector<double>> robustness,
                      std::vector<std::string> predicateNames);
    void clear();
    const search::StateBreakdown* breakdown() const { return m_breakdown.get(); }

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;

private:
    std::shared_ptr<const search::StateBreakdown> m_breakdown;
    std::vector<QString> m_captions;
    std::vector<std::vector<double>> m_robustness;
    std::vector<std::string> m_names;
};

} // namespace ltlens::widgets
