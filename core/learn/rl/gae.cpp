#include "gae.h"

#include <stdexcept>

namespace ltlens::learn {

void computeGae(int steps, int envs, std::span<const float> rewards, std::span<const float> values,
                std::span<const std::uint8_t> dones, std::span<const float> nextValues,
                double gamma, double lambda, std::span<float> advantages, std::span<float> returns)
{
    const auto n = static_cast<size_t>(steps) * static_cast<size_t>(envs);
    if (rewards.size() != n || values.size() != n || dones.size() != n || advantages.size() != n ||
        returns.size() != n || nextValues.size() != static_cast<size_t>(envs))
        throw std::invalid_argument("computeGae: buffer sizes do not match steps x envs");
    for (int e = 0; e < envs; ++e) {
        double next = nextValues[static_cast<size_t>(e)];
        double carry = 0.0;
        for (int t = steps - 1; t >= 0; --t) {
            const size_t k =
                static_cast<size_t>(t) * static_cast<size_t>(envs) + static_cast<size_t>(e);
            const double live = dones[k] ? 0.0 : 1.0;
            const double delta = rewards[k] + gamma * next * live - values[k];
            carry = delta + gamma * lambda * live * carry;
            advantages[k] = static_cast<float>(carry);
            returns[k] = static_cast<float>(carry + values[k]);
            next = values[k];
        }
    }
}

} // namespace ltlens::learn
