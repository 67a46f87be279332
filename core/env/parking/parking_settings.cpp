#include "parking_settings.h"

#include <ltlens/environment.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace ltlens::env::parking {

namespace {

using nlohmann::json;

constexpr int kMaxSpotsPerSide = 1000; // the scene draws every spot

std::string show(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::string show(const Range& r)
{
    return "[" + show(r.min) + ", " + show(r.max) + "]";
}

// One object of the settings. Errors name its fields by their path from the top ("walls.x"),
// as requireKnownSettings and setting<T> cannot: they know only the key.
class Fields {
public:
    // `path` is empty for the top level, which requireKnownSettings checks for being an object.
    Fields(const json& j, std::string path, const std::vector<std::string>& known)
        : m_json(j)
        , m_path(std::move(path))
    {
        if (!m_path.empty() && !j.is_object())
            throw SettingsError(m_path + ": expected an object, got " + j.dump());
        try {
            requireKnownSettings(j, known);
        } catch (const SettingsError& e) {
            if (m_path.empty())
                throw;
            throw SettingsError(m_path + "." + e.what());
        }
    }

    std::string name(const std::string& key) const
    {
        return m_path.empty() ? key : m_path + "." + key;
    }

    [[noreturn]] void fail(const std::string& key, const std::string& what) const
    {
        throw SettingsError(name(key) + ": " + what);
    }

    // What is wrong with the object as a whole.
    [[noreturn]] void failHere(const std::string& what) const
    {
        throw SettingsError(m_path + ": " + what);
    }

    const json* find(const std::string& key) const
    {
        const auto it = m_json.find(key);
        return it == m_json.end() ? nullptr : &*it;
    }

    // Only JSON numbers: nlohmann would read true as 1 and 2.5 as the integer 2.
    double number(const std::string& key, double fallback) const
    {
        const json* v = find(key);
        if (!v)
            return fallback;
        if (!v->is_number())
            fail(key, "expected a number, got " + v->dump());
        return v->get<double>();
    }

    double positive(const std::string& key, double fallback, const char* unit) const
    {
        const double v = number(key, fallback);
        if (!(v > 0.0))
            fail(key, "must be positive (" + std::string(unit) + "), got " + show(v));
        return v;
    }

    // A number fixes the value; [min, max] draws it uniformly.
    Range range(const std::string& key, const Range& fallback) const
    {
        const json* v = find(key);
        if (!v)
            return fallback;
        if (v->is_number())
            return {v->get<double>(), v->get<double>()};
        if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number())
            fail(key, "expected a number or a range [min, max], got " + v->dump());
        const Range r{(*v)[0].get<double>(), (*v)[1].get<double>()};
        if (r.min > r.max)
            fail(key, "the range's min exceeds its max, got " + show(r));
        return r;
    }

private:
    const json& m_json;
    std::string m_path;
};

double innerX(const Layout& lot)
{
    return lot.wallX - 0.5 * lot.wallThickness;
}

double innerY(const Layout& lot)
{
    return lot.wallY - 0.5 * lot.wallThickness;
}

void readWalls(const json& j, Layout& lot)
{
    const Fields f(j, "walls", {"x", "y", "thickness"});
    lot.wallThickness = f.positive("thickness", lot.wallThickness, "m");
    lot.wallX = f.positive("x", lot.wallX, "m");
    lot.wallY = f.positive("y", lot.wallY, "m");
    const std::string room = "must exceed half the thickness (" + show(0.5 * lot.wallThickness) +
                             " m), so that the lot has room";
    if (innerX(lot) <= 0.0)
        f.fail("x", room);
    if (innerY(lot) <= 0.0)
        f.fail("y", room);
}

void readSpots(const json& j, Layout& lot)
{
    const Fields f(j, "spots", {"per_side", "first_x", "spacing", "width", "inner_y", "outer_y"});
    if (const json* n = f.find("per_side")) {
        if (!n->is_number_integer() || n->get<long long>() < 1 ||
            n->get<long long>() > kMaxSpotsPerSide)
            f.fail("per_side", "expected an integer from 1 to " + std::to_string(kMaxSpotsPerSide) +
                                   ", got " + n->dump());
        lot.spotsPerSide = n->get<int>();
    }
    lot.spotFirstX = f.number("first_x", lot.spotFirstX);
    lot.spotWidth = f.positive("width", lot.spotWidth, "m");
    // Side by side unless told otherwise, as the paper's spots are.
    lot.spotSpacing = f.number("spacing", lot.spotWidth);
    if (lot.spotSpacing < lot.spotWidth)
        f.fail("spacing", "must be at least the width (" + show(lot.spotWidth) +
                              " m), so that spots do not overlap, got " + show(lot.spotSpacing));
    lot.spotInner = f.number("inner_y", lot.spotInner);
    if (lot.spotInner < 0.0)
        f.fail("inner_y", "must not be negative, got " + show(lot.spotInner));
    lot.spotOuter = f.number("outer_y", lot.spotOuter);
    if (lot.spotOuter <= lot.spotInner)
        f.fail("outer_y",
               "must exceed inner_y (" + show(lot.spotInner) + " m), got " + show(lot.spotOuter));
    if (lot.spotOuter > innerY(lot))
        f.fail("outer_y", "the spots must lie inside the walls (|y| <= " + show(innerY(lot)) +
                              ", their inner faces), got " + show(lot.spotOuter));
    const double left = lot.spotFirstX - 0.5 * lot.spotWidth;
    const double right =
        lot.spotFirstX + (lot.spotsPerSide - 1) * lot.spotSpacing + 0.5 * lot.spotWidth;
    if (left < -innerX(lot) || right > innerX(lot))
        f.failHere("the rows span x from " + show(left) + " to " + show(right) +
                   ", but the spots must lie inside the walls (|x| <= " + show(innerX(lot)) +
                   ", their inner faces)");
}

void readGoalSpot(const Fields& top, Layout& lot)
{
    const json* g = top.find("goal_spot");
    if (!g || g->is_null())
        return;
    const long long last = lot.spotCount() - 1;
    if (!g->is_number_integer() || g->get<long long>() < 0 || g->get<long long>() > last)
        top.fail("goal_spot", "expected null (a uniform spot every episode) or a spot index "
                              "from 0 to " +
                                  std::to_string(last) + ", got " + g->dump());
    lot.goalSpot = g->get<int>();
}

// The centre of a start must lie strictly between the walls' inner faces.
void requireInside(const Fields& f, const std::string& key, const Range& r, double inner)
{
    if (r.min <= -inner || r.max >= inner)
        f.fail(key, "must lie inside the walls (|" + key + "| < " + show(inner) +
                        ", their inner faces), got " + (r.min == r.max ? show(r.min) : show(r)));
}

void readStart(const json& j, Layout& lot)
{
    const Fields f(j, "start", {"x", "y", "heading"});
    lot.startX = f.range("x", lot.startX);
    lot.startY = f.range("y", lot.startY);
    lot.startHeading = f.range("heading", lot.startHeading);
    requireInside(f, "x", lot.startX, innerX(lot));
    requireInside(f, "y", lot.startY, innerY(lot));
}

void readOtherCar(const json& j, Layout& lot)
{
    if (j.is_null())
        throw SettingsError("other_car: expected an object, got null (the lot always has the "
                            "other car; a parked one has one start, speed 0 and "
                            "max_acceleration 0)");
    const Fields f(j, "other_car", {"starts", "speed", "max_acceleration"});
    const json* list = f.find("starts");
    if (list && (!list->is_array() || list->empty()))
        f.fail("starts", "expected a non-empty array of {x, y, heading}, got " + list->dump());
    if (list)
        lot.otherStarts.assign(list->size(), {});
    // The paper's starts are checked too: walls that were given may not hold them.
    for (size_t k = 0; k < lot.otherStarts.size(); ++k) {
        OtherStart& o = lot.otherStarts[k];
        const json none = json::object();
        const Fields s(list ? (*list)[k] : none, f.name("starts[" + std::to_string(k) + "]"),
                       {"x", "y", "heading"});
        if (list) {
            if (!s.find("x") || !s.find("y") || !s.find("heading"))
                s.failHere("give x, y and heading");
            o = {s.number("x", 0.0), s.number("y", 0.0), s.number("heading", 0.0)};
        }
        requireInside(s, "x", {o.x, o.x}, innerX(lot));
        requireInside(s, "y", {o.y, o.y}, innerY(lot));
    }
    lot.otherSpeed = f.number("speed", lot.otherSpeed);
    if (std::abs(lot.otherSpeed) > kMaxSpeed)
        f.fail("speed", "must lie in [-" + show(kMaxSpeed) + ", " + show(kMaxSpeed) +
                            "] m/s, got " + show(lot.otherSpeed));
    lot.otherMaxAcceleration = f.number("max_acceleration", lot.otherMaxAcceleration);
    if (lot.otherMaxAcceleration < 0.0)
        f.fail("max_acceleration",
               "must not be negative (m/s^2), got " + show(lot.otherMaxAcceleration));
}

} // namespace

Layout readLayout(const json& settings)
{
    const json empty = json::object();
    const json& j = settings.is_null() ? empty : settings;
    const Fields top(j, "", {"spots", "goal_spot", "walls", "start", "other_car"});
    // A missing section is read as {}, so that the paper's spots and starts are checked against
    // walls that were given.
    const auto section = [&](const char* key) -> const json& {
        const json* given = top.find(key);
        return given ? *given : empty;
    };
    Layout lot;
    // The walls first: the spots and the starts are checked against them.
    readWalls(section("walls"), lot);
    readSpots(section("spots"), lot);
    readGoalSpot(top, lot);
    readStart(section("start"), lot);
    readOtherCar(section("other_car"), lot);
    return lot;
}

json layoutJson(const Layout& lot)
{
    const auto range = [](const Range& r) { return json::array({r.min, r.max}); };
    json starts = json::array();
    for (const OtherStart& o : lot.otherStarts)
        starts.push_back({{"x", o.x}, {"y", o.y}, {"heading", o.heading}});
    return {{"spots",
             {{"per_side", lot.spotsPerSide},
              {"first_x", lot.spotFirstX},
              {"spacing", lot.spotSpacing},
              {"width", lot.spotWidth},
              {"inner_y", lot.spotInner},
              {"outer_y", lot.spotOuter}}},
            {"goal_spot", lot.goalSpot ? json(*lot.goalSpot) : json(nullptr)},
            {"walls", {{"x", lot.wallX}, {"y", lot.wallY}, {"thickness", lot.wallThickness}}},
            {"start",
             {{"x", range(lot.startX)},
              {"y", range(lot.startY)},
              {"heading", range(lot.startHeading)}}},
            {"other_car",
             {{"starts", starts},
              {"speed", lot.otherSpeed},
              {"max_acceleration", lot.otherMaxAcceleration}}}};
}

} // namespace ltlens::env::parking
