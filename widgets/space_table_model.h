#pragma once

#include "logic/space.h"

#include <QAbstractTableModel>

#include <memory>

namespace ltlens::widgets {

// The canonical classes of an explanation space as a table: formula, reference string, and how
// many bit vectors and reference strings each class has.
class SpaceTableModel : public QAbstractTableModel {
    Q_OBJECT
public:
    enum Column { Index, Formula, Reference, BitVectors, Strings, ColumnCount };

    explicit SpaceTableModel(QObject* parent = nullptr);
    void setSpace(std::shared_ptr<const logic::ExplanationSpace> space);
    const logic::ExplanationSpace* space() const { return m_space.get(); }

    int rowCount(const QModelIndex& parent = {}) const override;
    int columnCount(const QModelIndex& parent = {}) const override;
    QVariant data(const QModelIndex& index, int role) const override;
    QVariant headerData(int section, Qt::Orientation orientation, int role) const override;

private:
    std::shared_ptr<const logic::ExplanationSpace> m_space;
};

} // namespace ltlens::widgets
