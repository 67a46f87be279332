#pragma once

#include <vector>

#include <QElapsedTimer>
#include <QObject>
#include <QTimer>

namespace ltlens::gui {

// Measures how long the GUI thread's event loop goes without serving a short periodic timer:
// each tick records how late it came. Used by the responsiveness test and by
// `ltlens --measure-latency`.
class LatencyProbe : public QObject {
    Q_OBJECT
public:
    explicit LatencyProbe(int intervalMs = 5, QObject* parent = nullptr);
    void start();
    void stop();
    int ticks() const { return static_cast<int>(m_lateness.size()); }
    // How late the latest tick was, in ms, at worst and at the given quantile (0..1).
    double maxStallMs() const;
    double quantileStallMs(double q) const;

private:
    void tick();

    QTimer m_timer;
    QElapsedTimer m_clock;
    qint64 m_last = 0;
    int m_intervalMs;
    std::vector<double> m_lateness;
};

} // namespace ltlens::gui
