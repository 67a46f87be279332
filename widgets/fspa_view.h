#pragma once

#include "automaton/fspa.h"

#include <optional>
#include <string>
#include <vector>

#include <QWidget>

namespace ltlens::widgets {

// A drawing of a candidate's automaton: pending, goal and trap with their guards.
class FspaView : public QWidget {
    Q_OBJECT
public:
    explicit FspaView(QWidget* parent = nullptr);
    void setAutomaton(const logic::Explanation& e, std::vector<std::string> names);
    void clear();
    QSize sizeHint() const override { return {420, 200}; }

protected:
    void paintEvent(QPaintEvent* event) override;

private:
    std::optional<automaton::Fspa> m_fspa;
    std::vector<std::string> m_names;
};

} // namespace ltlens::widgets
