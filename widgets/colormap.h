#pragma once

#include <cstdint>
#include <vector>

#include <QColor>
#include <QString>

class QPalette;

namespace ltlens::search {
struct CandidateEvaluation;
}

namespace ltlens::widgets {

// The name of the score that ranks a candidate: "wKL", or "gap" (evaluation.score =
// optimality-gap).
QString scoreName(const search::CandidateEvaluation& e);

// Viridis (perceptually uniform, readable in grey scale and by most colour-blind readers):
// t = 0 is dark purple, t = 1 is yellow.
QColor viridis(double t);

// Whether text on `background` reads better in black than in white.
bool prefersDarkText(const QColor& background);

// Colours shared by the views, derived from the palette so light and dark themes both work.
QColor canvasColour(const QPalette& palette);       // background of a view
QColor canvasTextColour(const QPalette& palette);   // text and outlines on that background
QColor notEvaluatedColour(const QPalette& palette); // grey between background and text
QColor mixColours(const QColor& a, const QColor& b, double t); // a at t = 0, b at t = 1

// A distinct colour per search start (qualitative palette, cycles after 8 starts).
QColor startColour(int start);

// Maps wKL to colour on a log10 scale. Small wKL (close to the policy) is bright yellow, large is
// dark purple. The range is fixed (setRange) or follows the values seen so far (automatic).
class WklColourScale {
public:
    struct Tick {
        double logWkl;
        QString label;
    };

    // Values below this floor (the target itself scores ~0) are drawn with the best colour and do
    // not stretch an automatic range.
    static constexpr double kFloorLog = -9.0;

    void setRange(double minLogWkl, double maxLogWkl);
    void setAutomatic();
    bool isAutomatic() const { return m_automatic; }
    // Automatic ranges only: widens the range to include wkl (not search::kNoStatesWkl, which
    // is no wKL); returns whether it changed.
    bool include(double wkl);
    // Automatic ranges only: forgets every value seen.
    void reset();

    double minLog() const;
    double maxLog() const;
    // 0 at the smallest wKL of the range, 1 at the largest; clamped.
    double position(double wkl) const;
    QColor colour(double wkl) const;
    // Labelled ticks for a colour bar, recomputed only when the range changes.
    const std::vector<Tick>& ticks() const;
    // Bumped on every range change, so views know when cached colours are stale.
    int revision() const { return m_revision; }
    // What the colours stand for: "wKL", or "gap" for a run ranked by the optimality gap.
    void setScoreName(const QString& name) { m_scoreName = name; }
    const QString& scoreName() const { return m_scoreName; }

private:
    void changed();

    bool m_automatic = true;
    bool m_seen = false;
    double m_min = -3.0;
    double m_max = 0.0;
    int m_revision = 0;
    mutable bool m_ticksValid = false;
    mutable std::vector<Tick> m_ticks;
    QString m_scoreName = QStringLiteral("wKL");
};

// "3.21e-02", the form the views print wKL in (`decimals` after the point), or "no states" for
// a candidate none of whose evaluation states holds its phi_G (search::kNoStatesWkl).
// NaN (not computed: a run ranked by the optimality gap trains nothing) is "–".
QString formatWkl(double wkl, int decimals = 2);

// A return or a probability in 'format' with `precision`, "–" when NaN (not measured: a race's
// judgements below the full budget roll nothing out).
QString formatMeasured(double v, char format, int precision);

// A duration as the status bar and the jobs table show it: "42 s", "3:07", "1:02:05".
QString formatDuration(double seconds);

// Environment steps as the jobs table shows them: "412k", "2M".
QString formatSteps(std::int64_t steps);

} // namespace ltlens::widgets
