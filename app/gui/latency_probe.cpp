#include "latency_probe.h"

#include <algorithm>

namespace ltlens::gui {

LatencyProbe::LatencyProbe(int intervalMs, QObject* parent)
    : QObject(parent)
    , m_intervalMs(intervalMs)
{
    m_timer.setTimerType(Qt::PreciseTimer);
    m_timer.setInterval(intervalMs);
    connect(&m_timer, &QTimer::timeout, this, &LatencyProbe::tick);
}

void LatencyProbe::start()
{
    m_lateness.clear();
    m_clock.start();
    m_last = m_clock.nsecsElapsed();
    m_timer.start();
}

void LatencyProbe::stop()
{
    m_timer.stop();
}

void LatencyProbe::tick()
{
    const qint64 now = m_clock.nsecsElapsed();
    const double gapMs = static_cast<double>(now - m_last) / 1e6;
    m_last = now;
    m_lateness.push_back(std::max(0.0, gapMs - m_intervalMs));
}

double LatencyProbe::maxStallMs() const
{
    return m_lateness.empty() ? 0.0 : *std::max_element(m_lateness.begin(), m_lateness.end());
}

double LatencyProbe::quantileStallMs(double q) const
{
    if (m_lateness.empty())
        return 0.0;
    std::vector<double> sorted = m_lateness;
    const auto k =
        static_cast<size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
    return sorted[k];
}

} // namespace ltlens::gui
