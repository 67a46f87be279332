#pragma once

#include <QMainWindow>

#include <memory>

class QLabel;
class QTableView;
class QSortFilterProxyModel;

namespace ltlens::widgets {
class SpaceTableModel;
}

namespace ltlens::gui {

// The explorer's window. Until the explorer issue lands it shows the experiment's explanation
// space; the live search views are added there.
class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Loads an experiment; on bad input shows a message and keeps what was open. Returns success.
    bool openExperiment(const QString& path, bool interactive = true);
    QString lastError() const { return m_lastError; }

private:
    void createMenus();

    widgets::SpaceTableModel* m_model = nullptr;
    QSortFilterProxyModel* m_proxy = nullptr;
    QTableView* m_table = nullptr;
    QLabel* m_summary = nullptr;
    QString m_lastError;
};

} // namespace ltlens::gui
