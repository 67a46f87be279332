#include "ctf_model.h"

#include <algorithm>
#include <stdexcept>

namespace ltlens::env::ctf {

void encodeObservation(const CtfModel& model, const State& s, std::span<float> out)
{
    if (out.size() != static_cast<size_t>(kObservationSize))
        throw std::invalid_argument("encodeObservation: the output needs " +
                                    std::to_string(kObservationSize) + " floats, not " +
                                    std::to_string(out.size()));
    const Map& map = model.map();
    // A one-row map would divide by zero; its only row is then coordinate 0.
    const float rowScale = static_cast<float>(std::max(map.rows() - 1, 1));
    const float colScale = static_cast<float>(std::max(map.cols() - 1, 1));
    const Cell blue = map.freeCells()[static_cast<size_t>(s.blue)];
    const Cell red = map.freeCells()[static_cast<size_t>(s.red)];
    out[0] = static_cast<float>(blue.row) / rowScale;
    out[1] = static_cast<float>(blue.col) / colScale;
    out[2] = static_cast<float>(red.row) / rowScale;
    out[3] = static_cast<float>(red.col) / colScale;
    out[4] = s.redAlive ? 1.0F : 0.0F;
}

} // namespace ltlens::env::ctf
