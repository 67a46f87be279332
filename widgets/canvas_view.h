#pragma once

#include "zoom_pan.h"

#include <QWidget>

namespace ltlens::widgets {

// `base` at a pixel size; the views lay text out in pixels because they scale it themselves.
QFont pixelFont(const QFont& base, double pixels);

// Base of the custom-painted views: zoom with the wheel around the cursor, pan by dragging,
// reset with a double-click or R/Home/0, +/- to zoom, arrow keys to pan, export to PNG or SVG.
// Subclasses paint their content in scene coordinates through view().
class CanvasView : public QWidget {
    Q_OBJECT
public:
    explicit CanvasView(QWidget* parent = nullptr);

    // Fits the content into the view again and follows it on resizes until the user zooms or
    // pans.
    void resetView();
    // Pixels per scene unit in the current view.
    double zoom() const;
    // Multiplies the zoom around a widget position (the wheel's action, for tests and menus).
    void zoomBy(double factor, const QPointF& widgetPos);
    // Writes what the view shows: SVG when the name ends in .svg, otherwise PNG. Uses the widget's
    // size, or `size` when given. Returns false when the file could not be written.
    bool exportImage(const QString& file, const QSize& size = {});

protected:
    // The scene rectangle to fit; empty when there is nothing to show.
    virtual QRectF contentBounds() const = 0;
    // Pixels at the widget's edges that overlays (legend, controls) cover.
    virtual QMargins overlayMargins() const { return {}; }
    virtual double maxFitScale() const { return 40.0; }
    // How the view follows its content; by default all of contentBounds() centred in viewport.
    virtual void fitContent(ZoomPan& view, const QRectF& viewport) const;
    virtual double minScale() const { return 0.02; }
    virtual double maxScale() const { return 400.0; }
    // Paints everything, `area` in widget coordinates (the whole widget, or an export's size).
    virtual void paintContent(QPainter& painter, const QRect& area) = 0;
    // A press and release without dragging.
    virtual void clickedAt(const QPointF& widgetPos) = 0;
    virtual void hoveredAt(const QPointF& widgetPos) { Q_UNUSED(widgetPos); }
    virtual void hoverLeft() {}

    // The current mapping, fitted first if the view still follows its content.
    const ZoomPan& view() const;
    ZoomPan& mutableView();
    // Content changed its extent: refit on the next paint unless the user moved the view.
    void contentBoundsChanged();
    // Pans (marks the view as moved by the user) so that a scene point is visible.
    void ensureVisible(const QPointF& scene);
    // Pans (marks the view as moved by the user) so that a scene point is at the visible centre.
    void centreView(const QPointF& scene);
    bool userMovedView() const { return m_userMoved; }

    void paintEvent(QPaintEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    void mouseMoveEvent(QMouseEvent* event) override;
    void mouseReleaseEvent(QMouseEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;
    void keyPressEvent(QKeyEvent* event) override;
    void leaveEvent(QEvent* event) override;

private:
    void fitIfFollowing(const QSize& size) const;

    mutable ZoomPan m_view;
    mutable QSize m_fittedFor; // size the current fit was computed for; empty = refit
    bool m_userMoved = false;
    bool m_pressed = false;
    bool m_dragging = false;
    QPointF m_pressPos;
    QPointF m_lastPos;
};

} // namespace ltlens::widgets
