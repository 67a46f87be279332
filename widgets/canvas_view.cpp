#include "canvas_view.h"

#include "colormap.h"

#include <algorithm>
#include <cmath>

#include <QImage>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QSvgGenerator>
#include <QWheelEvent>

namespace ltlens::widgets {

namespace {
constexpr double kFitPadding = 12.0;   // pixels between a fitted scene and the view's edge
constexpr double kDragThreshold = 4.0; // pixels a press may move and still count as a click
} // namespace

QFont pixelFont(const QFont& base, double pixels)
{
    QFont font = base;
    font.setPixelSize(std::max(1, static_cast<int>(std::lround(pixels))));
    return font;
}

CanvasView::CanvasView(QWidget* parent)
    : QWidget(parent)
{
    setMouseTracking(true);
    setFocusPolicy(Qt::StrongFocus);
    setAttribute(Qt::WA_OpaquePaintEvent); // paintContent fills every pixel
    setMinimumSize(200, 150);
}

void CanvasView::resetView()
{
    m_userMoved = false;
    m_fittedFor = QSize();
    update();
}

double CanvasView::zoom() const
{
    return view().scale();
}

void CanvasView::zoomBy(double factor, const QPointF& widgetPos)
{
    fitIfFollowing(size());
    m_userMoved = true;
    m_view.zoomAround(widgetPos, factor, minScale(), maxScale());
    update();
}

bool CanvasView::exportImage(const QString& file, const QSize& requested)
{
    const QSize imageSize = requested.isValid() && !requested.isEmpty() ? requested : size();
    // A view that follows its content is fitted to the export's size; a moved one keeps its view.
    const ZoomPan saved = m_view;
    const QSize savedFit = m_fittedFor;
    fitIfFollowing(imageSize);
    bool ok = false;
    if (file.endsWith(QStringLiteral(".svg"), Qt::CaseInsensitive)) {
        QSvgGenerator generator;
        generator.setFileName(file);
        generator.setSize(imageSize);
        generator.setViewBox(QRect(QPoint(0, 0), imageSize));
        generator.setTitle(QStringLiteral("ltlens"));
        QPainter painter;
        if (painter.begin(&generator)) {
            paintContent(painter, QRect(QPoint(0, 0), imageSize));
            ok = painter.end();
        }
    } else {
        QImage image(imageSize, QImage::Format_ARGB32_Premultiplied);
        image.fill(canvasColour(palette()));
        {
            QPainter painter(&image);
            paintContent(painter, QRect(QPoint(0, 0), imageSize));
        }
        ok = image.save(file, "PNG");
    }
    m_view = saved;
    m_fittedFor = savedFit;
    return ok;
}

const ZoomPan& CanvasView::view() const
{
    fitIfFollowing(size());
    return m_view;
}

ZoomPan& CanvasView::mutableView()
{
    fitIfFollowing(size());
    return m_view;
}

void CanvasView::contentBoundsChanged()
{
    m_fittedFor = QSize();
    update();
}

void CanvasView::ensureVisible(const QPointF& scene)
{
    fitIfFollowing(size());
    const QRectF visible = QRectF(rect()).marginsRemoved(QMarginsF(overlayMargins()));
    if (visible.contains(m_view.toWidget(scene)))
        return;
    m_userMoved = true;
    m_view.centreOn(scene, visible.center());
    update();
}

void CanvasView::centreView(const QPointF& scene)
{
    fitIfFollowing(size());
    m_userMoved = true;
    m_view.centreOn(scene, QRectF(rect()).marginsRemoved(QMarginsF(overlayMargins())).center());
    update();
}

void CanvasView::fitIfFollowing(const QSize& forSize) const
{
    if (m_userMoved || m_fittedFor == forSize)
        return;
    const QRectF viewport = QRectF(QPointF(0, 0), QSizeF(forSize))
                                .marginsRemoved(QMarginsF(overlayMargins()))
                                .adjusted(kFitPadding, kFitPadding, -kFitPadding, -kFitPadding);
    fitContent(m_view, viewport);
    m_fittedFor = forSize;
}

void CanvasView::fitContent(ZoomPan& fitted, const QRectF& viewport) const
{
    fitted.fit(contentBounds(), viewport, maxFitScale());
}

void CanvasView::paintEvent(QPaintEvent*)
{
    QPainter painter(this);
    fitIfFollowing(size());
    paintContent(painter, rect());
}

void CanvasView::resizeEvent(QResizeEvent* event)
{
    QWidget::resizeEvent(event);
    update();
}

void CanvasView::wheelEvent(QWheelEvent* event)
{
    // 120 units per notch; 1.25x per notch feels neither sluggish nor jumpy.
    const double notches = event->angleDelta().y() / 120.0;
    if (notches == 0.0) {
        event->ignore();
        return;
    }
    zoomBy(std::pow(1.25, notches), event->position());
    hoveredAt(event->position());
    event->accept();
}

void CanvasView::mousePressEvent(QMouseEvent* event)
{
    if (event->button() != Qt::LeftButton && event->button() != Qt::MiddleButton) {
        QWidget::mousePressEvent(event);
        return;
    }
    m_pressed = true;
    m_dragging = event->button() == Qt::MiddleButton;
    m_pressPos = m_lastPos = event->position();
    event->accept();
}

void CanvasView::mouseMoveEvent(QMouseEvent* event)
{
    const QPointF pos = event->position();
    if (m_pressed) {
        if (!m_dragging && (pos - m_pressPos).manhattanLength() > kDragThreshold) {
            m_dragging = true;
            setCursor(Qt::ClosedHandCursor);
        }
        if (m_dragging) {
            fitIfFollowing(size());
            m_userMoved = true;
            m_view.pan(pos - m_lastPos);
            m_lastPos = pos;
            update();
        }
        event->accept();
        return;
    }
    hoveredAt(pos);
}

void CanvasView::mouseReleaseEvent(QMouseEvent* event)
{
    if (!m_pressed) {
        QWidget::mouseReleaseEvent(event);
        return;
    }
    const bool click = !m_dragging && event->button() == Qt::LeftButton;
    m_pressed = false;
    m_dragging = false;
    unsetCursor();
    if (click)
        clickedAt(event->position());
    event->accept();
}

void CanvasView::mouseDoubleClickEvent(QMouseEvent* event)
{
    if (event->button() == Qt::LeftButton) {
        resetView();
        event->accept();
        return;
    }
    QWidget::mouseDoubleClickEvent(event);
}

void CanvasView::keyPressEvent(QKeyEvent* event)
{
    const QPointF centre = QRectF(rect()).center();
    constexpr double kPanStep = 60.0;
    switch (event->key()) {
    case Qt::Key_R:
    case Qt::Key_Home:
    case Qt::Key_0:
        resetView();
        break;
    case Qt::Key_Plus:
    case Qt::Key_Equal:
        zoomBy(1.25, centre);
        break;
    case Qt::Key_Minus:
        zoomBy(0.8, centre);
        break;
    case Qt::Key_Left:
    case Qt::Key_Right:
    case Qt::Key_Up:
    case Qt::Key_Down: {
        const QPointF delta(event->key() == Qt::Key_Left    ? kPanStep
                            : event->key() == Qt::Key_Right ? -kPanStep
                                                            : 0.0,
                            event->key() == Qt::Key_Up     ? kPanStep
                            : event->key() == Qt::Key_Down ? -kPanStep
                                                           : 0.0);
        fitIfFollowing(size());
        m_userMoved = true;
        m_view.pan(delta);
        update();
        break;
    }
    default:
        QWidget::keyPressEvent(event);
        return;
    }
    event->accept();
}

void CanvasView::leaveEvent(QEvent* event)
{
    hoverLeft();
    QWidget::leaveEvent(event);
}

} // namespace ltlens::widgets
