#include "states_table_model.h"

namespace ltlens::widgets {

StatesTableModel::StatesTableModel(QObject* parent)
    : QAbstractTableModel(parent)
{}

void StatesTableModel::setBreakdown(std::shared_ptr<const search::StateBreakdown> breakdown,
                                    std::vector<QString> captions,
                                    std::vector<std::vector<double>> robustness,
                                    std::vector<std::string> predicateNames)
{
    beginResetModel();
    m_breakdown = std::move(breakdown);
    m_captions = std::move(captions);
    m_robustness = std::move(robustness);
    m_names = std::move(predicateNames);
    endResetModel();
}

void StatesTableModel::clear()
{
    beginResetModel();
    m_breakdown.reset();
    m_captions.clear();
    m_robustness.clear();
    endResetModel();
}

int StatesTableModel::rowCount(const QModelIndex& parent) const
{
    return parent.isValid() || !m_breakdown ? 0 : static_cast<int>(m_breakdown->states.size());
}

int StatesTableModel::columnCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : kFixedColumns + static_cast<int>(m_names.size());
}

QVariant StatesTableModel::data(const QModelIndex& index, int role) const
{
    if (!index.isValid() || !m_breakdown)
        return {};
    const auto row = static_cast<size_t>(index.row());
    const int col = index.column();
    auto value = [&]() -> double {
        switch (col) {
        case 0:
            return m_breakdown->states[row];
        case 1:
            return m_breakdown->weight[row];
        case 2:
            return m_breakdown->kl[row];
        case 3:
            return m_breakdown->contribution[row];
        default:
            return m_robustness[row][static_cast<size_t>(col - kFixedColumns)];
        }
    };
    if (role == SortRole)
        return value();
    if (role == Qt::DisplayRole) {
        if (col == 0)
            return row < m_captions.size() ? m_captions[row]
                                           : QString::number(m_breakdown->states[row]);
        if (col >= kFixedColumns)
            return QString::number(value(), 'f', 2);
        return QString::number(value(), 'e', 3);
    }
    if (role == Qt::ToolTipRole && col >= kFixedColumns)
        return value() > 0 ? tr("holds (robustness > 0)") : tr("does not hold");
    if (role == Qt::TextAlignmentRole)
        return col == 0 ? int(Qt::AlignLeft | Qt::AlignVCenter)
                        : int(Qt::AlignRight | Qt::AlignVCenter);
    return {};
}

QVariant StatesTableModel::headerData(int section, Qt::Orientation orientation, int role) const
{
    if (orientation != Qt::Horizontal || role != Qt::DisplayRole)
        return QAbstractTableModel::headerData(section, orientation, role);
    switch (section) {
    case 0:
        return tr("State");
    case 1:
        return tr("Weight");
    case 2:
        return tr("KL");
    case 3:
        return tr("w·KL");
    default:
        return QString::fromStdString(m_names[static_cast<size_t>(section - kFixedColumns)]);
    }
}

} // namespace ltlens::widgets
