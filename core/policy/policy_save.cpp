// Writing policy files: the weights-only format and TorchScript. Kept free of C++20 like
// torchscript_policy.cpp.
#include "policy_file.h"
#include "policy_impl.h"
#include "util/errors.h"
#include "weights_policy.h"

namespace ltlens::policy {

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& message)
{
    throw InputError(file + ": " + message);
}

WeightsPolicy::Tensor tensorOf(const torch::Tensor& t)
{
    const auto c = t.detach().to(torch::kFloat32).contiguous();
    WeightsPolicy::Tensor out;
    for (int64_t s : c.sizes())
        out.shape.push_back(static_cast<int>(s));
    out.values.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    return out;
}

// The MLP of an actor that ltlens exported (learn/rl/torch_nets.cpp records how it computes);
// nullopt for any other module.
std::optional<WeightsPolicy::Mlp> mlpOf(const torch::jit::Module& m, const PolicyInfo& info)
{
    if (!m.hasattr("ltlens_activation") || !m.attr("ltlens_activation").isString())
        return std::nullopt;
    // Input features other than capture-the-flag's cells exist only as TorchScript.
    if (!info.features.empty() && !m.hasattr("ltlens_cells_rows"))
        return std::nullopt;
    WeightsPolicy::Mlp mlp;
    mlp.activation = m.attr("ltlens_activation").toStringRef();
    for (int k = 0;; ++k) {
        const std::string w = "w" + std::to_string(k), b = "b" + std::to_string(k);
        if (!m.hasattr(w) || !m.hasattr(b))
            break;
        mlp.weights.push_back(tensorOf(m.attr(w).toTensor()));
        mlp.biases.push_back(tensorOf(m.attr(b).toTensor()));
    }
    mlp.obsMean = tensorOf(m.attr("obs_mean").toTensor());
    mlp.obsStd = tensorOf(m.attr("obs_std").toTensor());
    mlp.obsClip = m.attr("ltlens_obs_clip").toDouble();
    if (info.actionKind == ActionKind::Gaussian) {
        mlp.stateDependentStd = !m.hasattr("log_std");
        if (mlp.stateDependentStd) {
            mlp.logStdMin = m.attr("ltlens_log_std_min").toDouble();
            mlp.logStdMax = m.attr("ltlens_log_std_max").toDouble();
        } else {
            mlp.logStd = tensorOf(m.attr("log_std").toTensor());
        }
    }
    if (m.hasattr("ltlens_cells_rows")) {
        mlp.cellsRows = static_cast<int>(m.attr("ltlens_cells_rows").toInt());
        mlp.cellsCols = static_cast<int>(m.attr("ltlens_cells_cols").toInt());
    }
    return mlp;
}

} // namespace

void TorchScriptPolicy::save(const std::filesystem::path& file, Format format) const
{
    save(file, m_impl->info.spec.value_or(""), format);
}

void TorchScriptPolicy::save(const std::filesystem::path& file, const std::string& spec,
                             Format format) const
{
    const auto& impl = *m_impl;
    if (format == Format::WeightsOnly) {
        std::optional<WeightsPolicy> weights = impl.weights;
        if (!weights) {
            std::optional<WeightsPolicy::Mlp> mlp;
            try {
                mlp = mlpOf(impl.module, impl.info);
            } catch (const c10::Error&) {
                mlp.reset();
            }
            if (!mlp)
                fail(file.string(), "only MLP policies that ltlens trained can be written in the "
                                    "weights-only format; write this one as TorchScript");
            PolicyInfo info = impl.info;
            info.file = file.string();
            weights = WeightsPolicy::fromMlp(std::move(info), std::move(*mlp));
        }
        weights->setSpec(spec);
        weights->write(file);
        return;
    }
    if (impl.weights)
        fail(file.string(), "a weights-only policy cannot be written as TorchScript");
    auto copy = impl.module.clone();
    // A module that was written without a spec (a user's file) gets the attribute; setattr alone
    // throws for a missing one (found by tst_policy_file::unwritableFile).
    if (copy.hasattr("spec") && copy.attr("spec").isString())
        copy.setattr("spec", spec);
    else if (!copy.hasattr("spec"))
        copy.register_attribute("spec", c10::StringType::get(), spec);
    else
        fail(file.string(), "the policy's spec attribute is not a string");
    try {
        copy.save(file.string());
    } catch (const c10::Error& e) {
        throw InputError(file.string() + ": cannot write the policy file (" +
                         e.what_without_backtrace() + ")");
    }
}

} // namespace ltlens::policy
