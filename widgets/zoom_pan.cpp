#include "zoom_pan.h"

#include <algorithm>

namespace ltlens::widgets {

void ZoomPan::fit(const QRectF& scene, const QRectF& viewport, double maxScale)
{
    if (scene.isEmpty() || viewport.isEmpty()) {
        m_scale = 1.0;
        m_offset = viewport.topLeft();
        return;
    }
    m_scale =
        std::min({viewport.width() / scene.width(), viewport.height() / scene.height(), maxScale});
    m_offset = viewport.center() - scene.center() * m_scale;
}

void ZoomPan::zoomAround(const QPointF& widgetPos, double factor, double minScale, double maxScale)
{
    const QPointF anchor = toScene(widgetPos);
    m_scale = std::clamp(m_scale * factor, minScale, maxScale);
    m_offset = widgetPos - anchor * m_scale;
}

void ZoomPan::centreOn(const QPointF& scene, const QPointF& widgetPos)
{
    m_offset = widgetPos - scene * m_scale;
}

} // namespace ltlens::widgets
