// libFuzzer target: the policy validator. The input chooses a module's attributes (present or
// not, of any type and value) and what its forward returns (shape, tuple or not, NaN and
// infinities); TorchScriptPolicy::fromModule and the batch evaluation must accept it or throw
// an InputError, never anything else.
#include "policy/policy_file.h"
#include "util/errors.h"

#include <cstdint>
#include <string>

#include <fuzzer/FuzzedDataProvider.h>
#include <torch/script.h>

namespace {

const char* const kNumbers[] = {"0.0",          "1.0",          "-1.0",          "1e30", "-1e30",
                                "float('nan')", "float('inf')", "float('-inf')", "0.5"};

void addAttribute(torch::jit::Module& m, const std::string& name, FuzzedDataProvider& in)
{
    switch (in.ConsumeIntegralInRange(0, 5)) {
    case 0:
        return; // missing
    case 1:
        m.register_attribute(name, c10::IntType::get(),
                             in.ConsumeIntegralInRange<std::int64_t>(-5, 1LL << 40));
        return;
    case 2:
        m.register_attribute(name, c10::StringType::get(), in.ConsumeRandomLengthString(24));
        return;
    case 3:
        m.register_attribute(name, c10::BoolType::get(), in.ConsumeBool());
        return;
    case 4:
        m.register_attribute(name, c10::FloatType::get(), in.ConsumeFloatingPoint<double>());
        return;
    default: {
        // The plausible values, so that the fuzzer reaches the checks behind the type checks.
        static const char* const kinds[] = {"discrete", "gaussian"};
        if (name == "action_kind")
            m.register_attribute(name, c10::StringType::get(),
                                 std::string(kinds[in.ConsumeBool()]));
        else if (name == "obs_dim" || name == "action_dim")
            m.register_attribute(name, c10::IntType::get(),
                                 in.ConsumeIntegralInRange<std::int64_t>(0, 9));
        else if (name == "squash")
            m.register_attribute(name, c10::BoolType::get(), in.ConsumeBool());
        else
            m.register_attribute(name, c10::StringType::get(), std::string("toy"));
    }
    }
}

std::string full(const std::string& rows, int columns, const char* value)
{
    return "torch.full([" + rows + ", " + std::to_string(columns) + "], " + value + ")";
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
    FuzzedDataProvider in(data, size);
    torch::jit::Module m("Fuzzed");
    for (const char* name :
         {"ltlens_env", "obs_dim", "action_kind", "action_dim", "squash", "spec", "ltlens_learner"})
        addAttribute(m, name, in);
    const int n = in.ConsumeIntegralInRange(0, 9);
    const int k = in.ConsumeIntegralInRange(0, 9);
    const char* v = kNumbers[in.ConsumeIntegralInRange<size_t>(0, std::size(kNumbers) - 1)];
    const char* w = kNumbers[in.ConsumeIntegralInRange<size_t>(0, std::size(kNumbers) - 1)];
    std::string body;
    switch (in.ConsumeIntegralInRange(0, 4)) {
    case 0:
        body = "def forward(self, obs: Tensor) -> Tensor:\n    return " +
               full("obs.size(0)", n, v) + "\n";
        break;
    case 1:
        body = "def forward(self, obs: Tensor) -> Tuple[Tensor, Tensor]:\n    return (" +
               full("obs.size(0)", n, v) + ", " + full("obs.size(0)", k, w) + ")\n";
        break;
    case 2:
        body = "def forward(self, obs: Tensor) -> Tensor:\n    return torch.full([" +
               std::to_string(n) + "], " + v + ")\n";
        break;
    case 3:
        body = "def forward(self, obs: Tensor) -> Tensor:\n    return " +
               full(std::to_string(k), n, v) + "\n";
        break;
    default:
        body = "def forward(self, obs: Tensor) -> int:\n    return " + std::to_string(n) + "\n";
    }
    m.define(body);
    try {
        const auto policy = ltlens::policy::TorchScriptPolicy::fromModule(m, "fuzzed.pt");
        const auto& info = policy.info();
        if (info.obsDim > 16)
            return 0;
        const int rows = in.ConsumeIntegralInRange(0, 5);
        const ltlens::policy::ObservationBatch obs =
            ltlens::policy::ObservationBatch::Zero(rows, info.obsDim);
        if (info.actionKind == ltlens::policy::ActionKind::Discrete)
            (void)policy.logProbabilities(obs);
        else
            (void)policy.gaussian(obs);
    } catch (const ltlens::InputError&) {
    }
    return 0;
}
