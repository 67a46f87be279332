#pragma once

#include <cstdint>
#include <span>

namespace ltlens::learn {

// Generalised advantage estimation over a rollout of `steps` x `envs` (row t, column e, row-major).
//   delta_t = r_t + gamma V_{t+1} (1 - done_t) - V_t,   A_t = delta_t + gamma lambda (1 - done_t)
//   A_{t+1}
// done_t: the episode ended after step t (terminated or truncated). A truncated step must carry
// gamma V(last observation) in its reward already, so the cut only stops the trace.
// nextValues: V of the observation after the last step, per environment.
// Writes advantages and returns (A + V), both steps x envs.
void computeGae(int steps, int envs, std::span<const float> rewards, std::span<const float> values,
                std::span<const std::uint8_t> dones, std::span<const float> nextValues,
                double gamma, double lambda, std::span<float> advantages, std::span<float> returns);

} // namespace ltlens::learn
