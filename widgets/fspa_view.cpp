#include "fspa_view.h"

#include <cmath>

#include <QPainter>
#include <QPainterPath>

namespace ltlens::widgets {

namespace {

QString unicodeGuard(const logic::Formula& f, const std::vector<std::string>& names)
{
    QString s = QString::fromStdString(logic::toAscii(f, names));
    s.replace("!", "¬").replace("&", " ∧ ").replace("|", " ∨ ").replace("psi", "ψ");
    return s;
}

void arrowHead(QPainter& p, QPointF tip, QPointF from)
{
    const QPointF d = tip - from;
    const double len = std::hypot(d.x(), d.y());
    if (len < 1e-6)
        return;
    const QPointF u = d / len, n(-u.y(), u.x());
    QPolygonF head;
    head << tip << tip - u * 9 + n * 4.5 << tip - u * 9 - n * 4.5;
    p.drawPolygon(head);
}

} // namespace

FspaView::FspaView(QWidget* parent)
    : QWidget(parent)
{
    setMinimumHeight(170);
}

void FspaView::setAutomaton(const logic::Explanation& e, std::vector<std::string> names)
{
    m_fspa.emplace(e);
    m_names = std::move(names);
    update();
}

void FspaView::clear()
{
    m_fspa.reset();
    update();
}

void FspaView::paintEvent(QPaintEvent*)
{
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    p.fillRect(rect(), palette().base());
    const QColor text = palette().color(QPalette::Text);
    if (!m_fspa) {
        p.setPen(palette().color(QPalette::PlaceholderText));
        p.drawText(rect(), Qt::AlignCenter, tr("No candidate selected"));
        return;
    }
    const double w = width(), h = height();
    const double r = std::min(26.0, h / 7);
    const QPointF pending(w * 0.18, h * 0.5), goal(w * 0.82, h * 0.25), trap(w * 0.82, h * 0.75);
    const auto& edges = m_fspa->edges();
    p.setFont(font());
    auto edge = [&](QPointF a, QPointF b, const logic::Formula& guard, QColor colour, bool above) {
        const QPointF d = b - a;
        const double len = std::hypot(d.x(), d.y());
        const QPointF u = d / len;
        const QPointF s = a + u * r, t = b - u * r;
        p.setPen(QPen(colour, 1.6));
        p.drawLine(s, t);
        p.setBrush(colour);
        arrowHead(p, t, s);
        p.setPen(text);
        const QString label = unicodeGuard(guard, m_names);
        const QPointF mid = (s + t) / 2;
        const QRectF box(mid.x() - w * 0.3, above ? mid.y() - 24 : mid.y() + 4, w * 0.6, 20);
        p.drawText(box, Qt::AlignCenter,
                   p.fontMetrics().elidedText(label, Qt::ElideRight, int(w * 0.6)));
    };
    edge(pending, goal, edges[0].guard, QColor(40, 160, 80), true);
    edge(pending, trap, edges[1].guard, QColor(200, 60, 60), false);
    // Self-loop on pending.
    p.setPen(QPen(text, 1.4));
    p.setBrush(Qt::NoBrush);
    const QRectF loop(pending.x() - r * 0.8, pending.y() - r * 2.3, r * 1.6, r * 1.6);
    p.drawArc(loop, -30 * 16, 240 * 16);
    p.setPen(text);
    p.drawText(QRectF(4, pending.y() - r * 2.3 - 22, w * 0.5, 20), Qt::AlignLeft | Qt::AlignVCenter,
               p.fontMetrics().elidedText(unicodeGuard(edges[2].guard, m_names), Qt::ElideRight,
                                          int(w * 0.5)));
    auto state = [&](QPointF c, const QString& name, QColor fill, bool doubleRing) {
        p.setPen(QPen(text, 1.5));
        p.setBrush(fill);
        p.drawEllipse(c, r, r);
        if (doubleRing) {
            p.setBrush(Qt::NoBrush);
            p.drawEllipse(c, r - 4, r - 4);
        }
        p.setPen(Qt::black);
        p.drawText(QRectF(c.x() - r, c.y() - r, 2 * r, 2 * r), Qt::AlignCenter, name);
    };
    state(pending, tr("pending"), QColor(235, 235, 235), false);
    state(goal, tr("goal"), QColor(190, 235, 200), true);
    state(trap, tr("trap"), QColor(245, 200, 200), false);
    // Initial arrow.
    p.setPen(QPen(text, 1.4));
    p.setBrush(text);
    const QPointF in(pending.x() - r - 22, pending.y());
    p.drawLine(in, pending - QPointF(r, 0));
    arrowHead(p, pending - QPointF(r, 0), in);
}

} // namespace ltlens::widgets
