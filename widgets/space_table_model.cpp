#include "space_table_model.h"

#include "logic/printers.h"

namespace ltlens::widgets {

SpaceTableModel::SpaceTableModel(QObject* parent)
    : QAbstractTableModel(parent)
{}

void SpaceTableModel::setSpace(std::shared_ptr<const logic::ExplanationSpace> space)
{
    beginResetModel();
    m_space = std::move(space);
    endResetModel();
}

int SpaceTableModel::rowCount(const QModelIndex& parent) const
{
    if (parent.isValid() || !m_space)
        return 0;
    return m_space->classCount();
}

int SpaceTableModel::columnCount(const QModelIndex& parent) const
{
    return parent.isValid() ? 0 : ColumnCount;
}

QVariant SpaceTableModel::data(const QModelIndex& index, int role) const
{
    if (!m_space || !index.isValid())
        return {};
    const auto& cls = m_space->classes()[static_cast<size_t>(index.row())];
    if (role == Qt::DisplayRole || role == Qt::ToolTipRole) {
        switch (index.column()) {
        case Index:
            return index.row() + 1;
        case Formula:
            return QString::fromStdString(logic::toUnicode(cls.canonical, m_space->names()));
        case Reference:
            return QString::fromStdString(logic::toReference(cls.canonical, m_space->names()));
        case BitVectors:
            return cls.bitVectors;
        case Strings:
            return cls.referenceStrings;
        default:
            return {};
        }
    }
    if (role == Qt::TextAlignmentRole && index.column() != Formula && index.column() != Reference)
        return int(Qt::AlignRight | Qt::AlignVCenter);
    return {};
}

QVariant SpaceTableModel::headerData(int section, Qt::Orientation orientation, int role) const
{
    if (orientation != Qt::Horizontal || role != Qt::DisplayRole)
        return QAbstractTableModel::headerData(section, orientation, role);
    switch (section) {
    case Index:
        return tr("#");
    case Formula:
        return tr("Explanation");
    case Reference:
        return tr("Reference format");
    case BitVectors:
        return tr("Bit vectors");
    case Strings:
        return tr("Strings");
    default:
        return {};
    }
}

} // namespace ltlens::widgets
