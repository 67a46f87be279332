#include "ctf_scene.h"

namespace ltlens::env::ctf {

Scene sceneOf(const CtfModel& model, const State& s)
{
    const Map& map = model.map();
    Scene scene;
    scene.width = map.cols();
    scene.height = map.rows();
    for (int r = 0; r < map.rows(); ++r)
        for (int c = 0; c < map.cols(); ++c) {
            const Cell cell{r, c};
            std::string role = "territory-none";
            if (!map.isFree(cell))
                role = "obstacle";
            else if (map.inBlueTerritory(cell))
                role = "territory-blue";
            else if (map.inRedTerritory(cell))
                role = "territory-red";
            scene.shapes.push_back(
                {Shape::Kind::Rect, role, double(c), double(r), 1.0, 1.0, 0.0, {}});
        }
    const auto flag = [&](Cell c, const char* role, const char* label) {
        scene.shapes.push_back(
            {Shape::Kind::Rect, role, c.col + 0.2, c.row + 0.2, 0.6, 0.6, 0.0, label});
    };
    flag(map.blueFlag(), "flag-blue", "blue flag");
    flag(map.redFlag(), "flag-red", "red flag");
    const Cell blue = map.freeCells()[static_cast<size_t>(s.blue)];
    const Cell red = map.freeCells()[static_cast<size_t>(s.red)];
    scene.shapes.push_back({Shape::Kind::Circle, s.redAlive ? "agent-red" : "agent-dead",
                            red.col + 0.5, red.row + 0.5, 0.32, 0.0, 0.0,
                            s.redAlive ? "red" : "red (dead)"});
    scene.shapes.push_back({Shape::Kind::Circle, "agent-blue", blue.col + 0.5, blue.row + 0.5, 0.32,
                            0.0, 0.0, "blue"});
    scene.caption = "blue (" + std::to_string(blue.row) + "," + std::to_string(blue.col) +
                    "), red (" + std::to_string(red.row) + "," + std::to_string(red.col) + ")" +
                    (s.redAlive ? "" : " dead");
    return scene;
}

std::string stateCaption(const CtfModel& model, const State& s)
{
    const auto& cells = model.map().freeCells();
    const auto b = cells[static_cast<size_t>(s.blue)];
    const auto r = cells[static_cast<size_t>(s.red)];
    return "b(" + std::to_string(b.row) + "," + std::to_string(b.col) + ") r(" +
           std::to_string(r.row) + "," + std::to_string(r.col) + ")" + (s.redAlive ? "" : " dead");
}

} // namespace ltlens::env::ctf
