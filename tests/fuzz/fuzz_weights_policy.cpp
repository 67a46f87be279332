// libFuzzer target: the weights-only policy format. Any bytes must parse into a policy that
// evaluates without a memory error, or throw an InputError, never anything else. The seed
// corpus holds a table and MLP policies that train-target wrote.
#include "policy/weights_policy.h"
#include "util/errors.h"

#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using ltlens::policy::ActionKind;
    using ltlens::policy::WeightsPolicy;
    try {
        const auto policy = WeightsPolicy::parse(
            std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.ltp");
        const auto& info = policy.info();
        if (info.obsDim > 4096 || info.actionDim > 4096)
            return 0; // valid, and too wide to evaluate quickly
        ltlens::policy::ObservationBatch obs(3, info.obsDim);
        for (Eigen::Index i = 0; i < obs.size(); ++i)
            obs.data()[i] = static_cast<float>(i % 7) / 6.0F - (i == 4 ? 2.0F : 0.0F);
        if (info.actionKind == ActionKind::Discrete)
            (void)policy.logits(obs);
        else
            (void)policy.gaussian(obs);
        (void)WeightsPolicy::parse(policy.serialise(), "fuzz.ltp");
    } catch (const ltlens::InputError&) {
    }
    return 0;
}
