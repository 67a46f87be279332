#pragma once

#include "store/run_result.h"

#include <QTextBrowser>

namespace ltlens {
struct Experiment;
}

namespace ltlens::gui {

// The text under the results table: what an opened experiment holds before any run, and after
// a run its answer, the paper's table of the best candidates and, for a landscape, the
// single-start figures.
class RunSummaryView : public QTextBrowser {
    Q_OBJECT
public:
    explicit RunSummaryView(QWidget* parent = nullptr);

    // An experiment opened and ready: its predicates, space size and target.
    void showExperiment(const Experiment& experiment, int classes, std::int64_t strings,
                        const std::string& targetDescription);
    // A finished run, or a stored one (`withAnswer` adds the answer line and its warnings).
    void showRun(const store::RunResult& run, bool withAnswer = true);
};

} // namespace ltlens::gui
