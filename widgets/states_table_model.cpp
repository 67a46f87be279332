#include "states_table_model.h"

namespace ltlens::widgets {

StatesTableModel::StatesTableModel(QObject* parent)
    : QAbstractTableModel(parent)
{}

void StatesTableModel::setBreakdown(std::shared_ptr<const search::StateBreakdown> breakdown,
                                    Describe describe, Robustness robustness,
                                    std::vector<std::string> predicateNames)
{
    beginResetModel();
    m_breakdown = std::move(breakdown);
    m_describe = std::move(describe);
    m_robustness = std::move(robustness);
    m_names = std::move(predicateNames);
    endResetModel();
}

void StatesTableModel::clear()
{
    beginResetModel();
    m_breakdown.reset();
    m_describe = {};
    m_robustness = {};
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

double StatesTableModel::value(int row, int column) const
{
    const auto r = static_cast<size_t>(row);
    switch (column) {
    case 0:
        return m_breakdown->states[r];
    case 1:
        return m_breakdown->weight[r];
    case 2:
        return m_breakdown->kl[r];
    case 3:
        return m_breakdown->contribution[r];
    default:
        return m_robustness ? m_robustness(m_breakdown->states[r], column - kFixedColumns) : 0.0;
    }
}

QVariant StatesTableModel::data(const QModelIndex& index, int role) const
{
    if (!index.isValid() || !m_breakdown)
        return {};
    const int row = index.row();
    const int col = index.column();
    if (role == SortRole)
        return value(row, col);
    if (role == Qt::DisplayRole) {
        if (col == 0) {
            const int state = m_breakdown->states[static_cast<size_t>(row)];
            return m_describe ? m_describe(state) : QString::number(state);
        }
        if (col >= kFixedColumns)
            return QString::number(value(row, col), 'f', 2);
        return QString::number(value(row, col), 'e', 3);
    }
    if (role == Qt::ToolTipRole && col >= kFixedColumns)
        return value(row, col) > 0 ? tr("holds (robustness > 0)") : tr("does not hold");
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

bool StatesSortProxy::lessThan(const QModelIndex& left, const QModelIndex& right) const
{
    const auto* model = static_cast<const StatesTableModel*>(sourceModel());
    const double a = model->value(left.row(), left.column());
    const double b = model->value(right.row(), right.column());
    // Ties by state index, so the order does not depend on the sort algorithm.
    if (a != b)
        return a < b;
    return model->value(left.row(), 0) < model->value(right.row(), 0);
}

} // namespace ltlens::widgets
