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
    setMinimumHeight(200);
}

void FspaView::setAutomaton(const logic::Explanation& e, std::vector<std::string> names)
{
    m_fspa.emplace(e);
    m_names = std::move(names);
    const auto& edges = m_fspa->edges();
    setToolTip(tr("to goal: %1\nto trap: %2\nstay: %3")
                   .arg(unicodeGuard(edges[0].guard, m_names),
                        unicodeGuard(edges[1].guard, m_names),
                        unicodeGuard(edges[2].guard, m_names)));
    update();
}

void FspaView::clear()
{
    m_fspa.reset();
    setToolTip({});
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
    // The diagram on top; the guards, too long to sit on the edges, listed underneath with the
    // colour of their edge.
    const QFontMetrics fm = p.fontMetrics();
    const double line = fm.height() + 2;
    const double w = width();
    const double h = height() - 3 * line - 6;
    const double r = std::min(24.0, h / 4.2);
    const QPointF pending(w * 0.22, h * 0.55), goal(w * 0.78, h * 0.25), trap(w * 0.78, h * 0.8);
    const auto& edges = m_fspa->edges();
    const QColor goalColour(40, 160, 80), trapColour(200, 60, 60);
    auto edge = [&](QPointF a, QPointF b, QColor colour) {
        const QPointF d = b - a;
        const double len = std::hypot(d.x(), d.y());
        const QPointF u = d / len;
        const QPointF s = a + u * r, t = b - u * r;
        p.setPen(QPen(colour, 1.8));
        p.drawLine(s, t);
        p.setBrush(colour);
        arrowHead(p, t, s);
    };
    edge(pending, goal, goalColour);
    edge(pending, trap, trapColour);
    // Self-loop on pending.
    p.setPen(QPen(text, 1.4));
    p.setBrush(Qt::NoBrush);
    const QRectF loop(pending.x() - r * 0.8, pending.y() - r * 2.3, r * 1.6, r * 1.6);
    p.drawArc(loop, -30 * 16, 240 * 16);
    auto guardLine = [&](int k, QColor colour, const QString& what, const logic::Formula& guard) {
        const QRectF row(6, h + 4 + k * line, w - 12, line);
        p.setPen(QPen(colour, 3));
        p.drawLine(QPointF(row.left(), row.center().y()),
                   QPointF(row.left() + 14, row.center().y()));
        p.setPen(text);
        const QString label = what + ": " + unicodeGuard(guard, m_names);
        p.drawText(row.adjusted(20, 0, 0, 0), Qt::AlignLeft | Qt::AlignVCenter,
                   fm.elidedText(label, Qt::ElideRight, int(row.width() - 20)));
    };
    guardLine(0, goalColour, tr("to goal"), edges[0].guard);
    guardLine(1, trapColour, tr("to trap"), edges[1].guard);
    guardLine(2, text, tr("stay"), edges[2].guard);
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
