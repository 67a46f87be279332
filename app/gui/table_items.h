#pragma once

#include <QStringList>
#include <QTableWidgetItem>

class QTableWidget;
class QWidget;

namespace ltlens::gui {

// A table cell that sorts by the number in Qt::UserRole, not by its text (scores are shown in
// scientific notation); NaN, a figure not computed, sorts last.
class NumberItem : public QTableWidgetItem {
public:
    NumberItem(const QString& text, double value);
    bool operator<(const QTableWidgetItem& other) const override;
};

// A read-only table of whole rows with these headers, the last column stretched.
QTableWidget* makeTable(int rows, const QStringList& headers, QWidget* parent);

} // namespace ltlens::gui
