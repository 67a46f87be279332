#include "scene_view.h"

#include <algorithm>

#include <QPainter>

namespace ltlens::widgets {

namespace {

constexpr int kCaptionFlags = Qt::AlignCenter | Qt::TextWordWrap;

QColor fillFor(const std::string& role, bool dark)
{
    if (role == "territory-blue")
        return dark ? QColor(40, 62, 104) : QColor(206, 222, 247);
    if (role == "territory-red")
        return dark ? QColor(104, 44, 44) : QColor(247, 211, 206);
    if (role == "territory-none")
        return dark ? QColor(70, 70, 70) : QColor(230, 230, 230);
    if (role == "obstacle" || role == "wall")
        return dark ? QColor(20, 20, 20) : QColor(70, 70, 70);
    if (role == "flag-blue")
        return QColor(30, 90, 220);
    if (role == "flag-red")
        return QColor(210, 40, 40);
    if (role == "agent-blue")
        return QColor(20, 70, 200);
    if (role == "agent-red")
        return QColor(200, 30, 30);
    if (role == "agent-dead")
        return QColor(140, 140, 140);
    if (role == "goal")
        return QColor(40, 170, 80);
    if (role == "spot")
        return dark ? QColor(88, 88, 88) : QColor(248, 248, 248);
    if (role == "hazard")
        return QColor(150, 60, 200);
    if (role == "vase")
        return QColor(215, 140, 30);
    if (role == "lidar-hazard")
        return QColor(150, 60, 200, 120);
    if (role == "lidar-goal")
        return QColor(40, 170, 80, 140);
    return dark ? QColor(200, 200, 200) : QColor(60, 60, 60);
}

} // namespace

SceneView::SceneView(QWidget* parent)
    : QWidget(parent)
{
    setMinimumSize(110, 110);
}

void SceneView::setScene(env::Scene scene)
{
    m_scene = std::move(scene);
    // The whole caption, also when the widget is too small to show it.
    setToolTip(QString::fromStdString(m_scene.caption));
    update();
}

QRect SceneView::captionRect() const
{
    constexpr int kMargin = 4;
    const QRect line(kMargin, 0, std::max(1, width() - 2 * kMargin), 0);
    const int textHeight = fontMetrics()
                               .boundingRect(line.adjusted(0, 0, 0, 100000), kCaptionFlags,
                                             QString::fromStdString(m_scene.caption))
                               .height();
    const int h = std::min(std::max(textHeight, fontMetrics().height()) + 6, height() / 2);
    return {kMargin, height() - h, line.width(), h};
}

void SceneView::clear()
{
    m_scene = {};
    setToolTip({});
    update();
}

void SceneView::paintEvent(QPaintEvent*)
{
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette().base());
    if (m_scene.width <= 0 || m_scene.height <= 0) {
        p.setPen(palette().color(QPalette::PlaceholderText));
        p.drawText(rect(), Qt::AlignCenter, tr("Select a state"));
        return;
    }
    const bool dark = palette().color(QPalette::Base).lightness() < 128;
    const QRect caption = captionRect();
    const QRectF area = QRectF(rect()).adjusted(6, 6, -6, -6 - caption.height());
    const double scale = std::min(area.width() / m_scene.width, area.height() / m_scene.height);
    const QPointF origin(area.left() + (area.width() - scale * m_scene.width) / 2,
                         area.top() + (area.height() - scale * m_scene.height) / 2);
    auto toView = [&](double x, double y) { return origin + QPointF(x * scale, y * scale); };
    const QPen grid(dark ? QColor(90, 90, 90) : QColor(255, 255, 255), 1);
    for (const auto& s : m_scene.shapes) {
        const QColor fill = fillFor(s.role, dark);
        switch (s.kind) {
        case env::Shape::Kind::Rect: {
            const QRectF r(toView(s.x, s.y), QSizeF(s.w * scale, s.h * scale));
            const bool isFlag = s.role.rfind("flag", 0) == 0;
            p.setPen(isFlag ? QPen(fill.darker(140), 1) : grid);
            p.setBrush(fill);
            if (isFlag) {
                // A pennant: pole plus triangle, readable at any size.
                const QPointF base = r.bottomLeft() + QPointF(r.width() * 0.2, 0);
                p.drawLine(base, base - QPointF(0, r.height()));
                QPolygonF tri;
                tri << base - QPointF(0, r.height())
                    << base - QPointF(-r.width() * 0.75, r.height() * 0.75)
                    << base - QPointF(0, r.height() * 0.5);
                p.drawPolygon(tri);
            } else {
                p.drawRect(r);
            }
            break;
        }
        case env::Shape::Kind::Circle: {
            p.setPen(QPen(fill.darker(150), 1.5));
            p.setBrush(fill);
            p.drawEllipse(toView(s.x, s.y), s.w * scale, s.w * scale);
            if (s.role == "agent-dead") {
                p.setPen(QPen(Qt::white, 2));
                const double d = s.w * scale * 0.6;
                const QPointF c = toView(s.x, s.y);
                p.drawLine(c + QPointF(-d, -d), c + QPointF(d, d));
                p.drawLine(c + QPointF(-d, d), c + QPointF(d, -d));
            }
            break;
        }
        case env::Shape::Kind::Line:
            p.setPen(QPen(fill, 1.5));
            p.drawLine(toView(s.x, s.y), toView(s.x + s.w, s.y + s.h));
            break;
        case env::Shape::Kind::Text:
            p.setPen(palette().color(QPalette::Text));
            p.drawText(toView(s.x, s.y), QString::fromStdString(s.label));
            break;
        }
    }
    p.setPen(palette().color(QPalette::Text));
    p.drawText(caption, kCaptionFlags, QString::fromStdString(m_scene.caption));
}

} // namespace ltlens::widgets
