#include "colormap.h"

#include "search/evaluation.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <QCoreApplication>
#include <QPalette>

namespace ltlens::widgets {

namespace {

// Matplotlib's viridis sampled at ten even steps; linear interpolation between them stays within
// a few units of the full 256-entry table.
constexpr std::array<QRgb, 10> kViridis = {0x440154, 0x482878, 0x3e4989, 0x31688e, 0x26828e,
                                           0x1f9e89, 0x35b779, 0x6ece58, 0xb5de2b, 0xfde725};

// A lookup table so that colouring thousands of nodes costs no interpolation.
const std::array<QRgb, 256>& viridisTable()
{
    static const std::array<QRgb, 256> table = [] {
        std::array<QRgb, 256> out{};
        for (int k = 0; k < 256; ++k) {
            const double x = k / 255.0 * (kViridis.size() - 1);
            const auto lo = static_cast<size_t>(std::floor(x));
            const size_t hi = std::min(lo + 1, kViridis.size() - 1);
            const double f = x - static_cast<double>(lo);
            auto channel = [&](int shift) {
                const double a = (kViridis[lo] >> shift) & 0xff;
                const double b = (kViridis[hi] >> shift) & 0xff;
                return static_cast<int>(std::lround(a + (b - a) * f));
            };
            out[static_cast<size_t>(k)] = qRgb(channel(16), channel(8), channel(0));
        }
        return out;
    }();
    return table;
}

QString superscript(int value)
{
    static const char16_t digits[] = u"⁰¹²³⁴⁵⁶⁷⁸⁹";
    QString s;
    if (value < 0)
        s += QChar(u'⁻');
    const QString plain = QString::number(std::abs(value));
    for (QChar c : plain)
        s += QChar(digits[c.unicode() - u'0']);
    return s;
}

} // namespace

QColor viridis(double t)
{
    const double clamped = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
    return QColor(viridisTable()[static_cast<size_t>(std::lround(clamped * 255.0))]);
}

bool prefersDarkText(const QColor& background)
{
    // Relative luminance (sRGB weights); 0.45 rather than 0.5 because white text on mid tones
    // is the harder one to read.
    const double y =
        0.2126 * background.redF() + 0.7152 * background.greenF() + 0.0722 * background.blueF();
    return y > 0.45;
}

QColor canvasColour(const QPalette& palette)
{
    return palette.color(QPalette::Base);
}

QColor canvasTextColour(const QPalette& palette)
{
    return palette.color(QPalette::Text);
}

QColor mixColours(const QColor& a, const QColor& b, double t)
{
    auto mix = [t](double x, double y) { return x + (y - x) * t; };
    return QColor::fromRgbF(static_cast<float>(mix(a.redF(), b.redF())),
                            static_cast<float>(mix(a.greenF(), b.greenF())),
                            static_cast<float>(mix(a.blueF(), b.blueF())));
}

QColor notEvaluatedColour(const QPalette& palette)
{
    return mixColours(canvasColour(palette), canvasTextColour(palette), 0.22);
}

QColor startColour(int start)
{
    // Saturated hues that stay visible on top of viridis (no yellow-green, no purple-blue).
    static constexpr std::array<QRgb, 8> colours = {0xe6194b, 0xf58231, 0xf032e6, 0x00b4d8,
                                                    0xff8fab, 0x4363d8, 0x9a6324, 0x800000};
    return QColor(colours[static_cast<size_t>(std::abs(start) % static_cast<int>(colours.size()))]);
}

void WklColourScale::setRange(double minLogWkl, double maxLogWkl)
{
    m_automatic = false;
    m_min = std::min(minLogWkl, maxLogWkl);
    m_max = std::max(minLogWkl, maxLogWkl);
    changed();
}

void WklColourScale::setAutomatic()
{
    m_automatic = true;
    m_seen = false;
    changed();
}

bool WklColourScale::include(double wkl)
{
    // A candidate with no evaluation state has no wKL: its stand-in value would squeeze every
    // real wKL into one end of the scale.
    if (!m_automatic || !std::isfinite(wkl) || wkl == search::kNoStatesWkl)
        return false;
    const double value = std::max(std::log10(std::max(wkl, 1e-300)), kFloorLog);
    if (!m_seen) {
        m_seen = true;
        m_min = m_max = value;
        changed();
        return true;
    }
    if (value >= m_min && value <= m_max)
        return false;
    m_min = std::min(m_min, value);
    m_max = std::max(m_max, value);
    changed();
    return true;
}

void WklColourScale::reset()
{
    if (!m_automatic)
        return;
    m_seen = false;
    m_min = -3.0;
    m_max = 0.0;
    changed();
}

double WklColourScale::minLog() const
{
    // A single value (or none) still needs a non-empty range for the colour bar.
    return m_max - m_min < 1e-9 ? m_min - 0.5 : m_min;
}

double WklColourScale::maxLog() const
{
    return m_max - m_min < 1e-9 ? m_max + 0.5 : m_max;
}

double WklColourScale::position(double wkl) const
{
    const double value = std::max(std::log10(std::max(wkl, 1e-300)), kFloorLog);
    return std::clamp((value - minLog()) / (maxLog() - minLog()), 0.0, 1.0);
}

QColor WklColourScale::colour(double wkl) const
{
    return viridis(1.0 - position(wkl));
}

const std::vector<WklColourScale::Tick>& WklColourScale::ticks() const
{
    if (m_ticksValid)
        return m_ticks;
    m_ticks.clear();
    const double lo = minLog();
    const double hi = maxLog();
    const int first = static_cast<int>(std::ceil(lo - 1e-9));
    const int last = static_cast<int>(std::floor(hi + 1e-9));
    const int decades = last - first + 1;
    if (decades >= 2) {
        const int step = std::max(1, (decades + 5) / 6); // at most about six labels
        for (int d = first; d <= last; d += step)
            m_ticks.push_back({double(d), "10" + superscript(d)});
    } else {
        // Less than a decade: label the ends with their values.
        for (double v : {lo, hi})
            m_ticks.push_back({v, formatWkl(std::pow(10.0, v))});
    }
    m_ticksValid = true;
    return m_ticks;
}

void WklColourScale::changed()
{
    ++m_revision;
    m_ticksValid = false;
}

QString scoreName(const search::CandidateEvaluation& e)
{
    return e.rankedByGap ? QStringLiteral("gap") : QStringLiteral("wKL");
}

QString formatWkl(double wkl, int decimals)
{
    if (std::isnan(wkl))
        return QStringLiteral("–");
    if (wkl == search::kNoStatesWkl)
        return QCoreApplication::translate("ltlens::widgets", "no states");
    return QString::number(wkl, 'e', decimals);
}

QString formatMeasured(double v, char format, int precision)
{
    return std::isnan(v) ? QStringLiteral("–") : QString::number(v, format, precision);
}

QString formatSteps(std::int64_t steps)
{
    if (steps >= 1'000'000 && steps % 100'000 == 0)
        return QString::number(static_cast<double>(steps) / 1e6, 'g', 3) + 'M';
    if (steps >= 10'000)
        return QString::number(steps / 1000) + 'k';
    return QString::number(steps);
}

QString formatDuration(double seconds)
{
    const auto s = static_cast<long long>(std::lround(seconds));
    if (s < 60)
        return QStringLiteral("%1 s").arg(s);
    if (s < 3600)
        return QStringLiteral("%1:%2").arg(s / 60).arg(s % 60, 2, 10, QChar('0'));
    return QStringLiteral("%1:%2:%3")
        .arg(s / 3600)
        .arg(s / 60 % 60, 2, 10, QChar('0'))
        .arg(s % 60, 2, 10, QChar('0'));
}

} // namespace ltlens::widgets
