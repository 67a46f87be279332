#pragma once

#include <QPointF>
#include <QRectF>
#include <QTransform>

namespace ltlens::widgets {

// Scene-to-widget mapping of a zoomable view: widget = scene * scale + offset. No rotation, no
// separate x/y scales, so the inverse is exact and cheap.
class ZoomPan {
public:
    double scale() const { return m_scale; }
    QPointF offset() const { return m_offset; }

    QPointF toWidget(const QPointF& scene) const { return scene * m_scale + m_offset; }
    QRectF toWidget(const QRectF& scene) const
    {
        return {toWidget(scene.topLeft()), scene.size() * m_scale};
    }
    QPointF toScene(const QPointF& widget) const { return (widget - m_offset) / m_scale; }
    QRectF toScene(const QRectF& widget) const
    {
        return {toScene(widget.topLeft()), widget.size() / m_scale};
    }
    QTransform transform() const
    {
        return QTransform(m_scale, 0, 0, m_scale, m_offset.x(), m_offset.y());
    }

    // Shows all of `scene` centred in `viewport`, no larger than maxScale.
    void fit(const QRectF& scene, const QRectF& viewport, double maxScale);
    // Multiplies the scale by factor, keeping the scene point under `widgetPos` in place.
    void zoomAround(const QPointF& widgetPos, double factor, double minScale, double maxScale);
    void pan(const QPointF& widgetDelta) { m_offset += widgetDelta; }
    void set(double scale, const QPointF& offset)
    {
        m_scale = scale;
        m_offset = offset;
    }
    // Moves the view so that `scene` appears at `widgetPos`.
    void centreOn(const QPointF& scene, const QPointF& widgetPos);

private:
    double m_scale = 1.0;
    QPointF m_offset;
};

} // namespace ltlens::widgets
