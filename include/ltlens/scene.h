#pragma once

// Part of the ltlens SDK: no Qt, no torch, only the standard library.

#include <string>
#include <vector>

namespace ltlens::env {

// A drawing of one environment state in world coordinates (y grows downwards, like rows), with
// roles instead of colours: the GUI draws any environment from this and has no per-environment
// code.
struct Shape {
    enum class Kind { Rect, Circle, Line, Text };
    Kind kind = Kind::Rect;
    // What the shape is; the explorer picks its colour (unknown roles are drawn grey):
    // territory-none (a floor), territory-blue, territory-red, wall, obstacle, spot, goal,
    // hazard, vase, flag-blue, flag-red (rects drawn as pennants), agent-blue, agent-red,
    // agent-dead, lidar-goal, lidar-hazard, label.
    std::string role;
    double x = 0, y = 0; // rect: top-left; circle: centre; line: start; text: anchor
    double w = 0, h = 0; // rect: size; line: end point offset; circle: w = radius
    double heading = 0;  // radians, for agents with a direction
    std::string label;
};

struct Scene {
    double width = 0;
    double height = 0;
    std::vector<Shape> shapes;
    std::string caption;
};

} // namespace ltlens::env
