#include "table_script.h"

#include "util/errors.h"

#include <torch/script.h>

#include <algorithm>

namespace ltlens::policy {

void saveTableScript(const std::filesystem::path& file, const TableScript& table)
{
    using namespace torch::jit;
    const Eigen::MatrixXd& lp = table.logPolicy;
    Module m(table.moduleName);
    auto logits = torch::empty({lp.rows(), lp.cols()}, torch::kFloat32);
    auto out = logits.accessor<float, 2>();
    for (Eigen::Index s = 0; s < lp.rows(); ++s)
        for (Eigen::Index a = 0; a < lp.cols(); ++a)
            out[s][a] = static_cast<float>(std::max(lp(s, a), kTableLogFloor));
    m.register_buffer("logits", logits);
    for (const auto& [name, values] : table.indexBuffers) {
        auto buffer = torch::empty({static_cast<std::int64_t>(values.size())}, torch::kInt64);
        std::copy(values.begin(), values.end(), buffer.data_ptr<std::int64_t>());
        m.register_buffer(name, buffer);
    }
    for (const auto& [name, value] : table.intAttributes)
        m.register_attribute(name, c10::IntType::get(), value);
    const PolicyInfo& info = table.info;
    m.register_attribute("ltlens_env", c10::StringType::get(), info.env);
    m.register_attribute("obs_dim", c10::IntType::get(), static_cast<std::int64_t>(info.obsDim));
    m.register_attribute("action_kind", c10::StringType::get(), std::string("discrete"));
    m.register_attribute("action_dim", c10::IntType::get(),
                         static_cast<std::int64_t>(info.actionDim));
    m.register_attribute("squash", c10::BoolType::get(), false);
    m.register_attribute("spec", c10::StringType::get(), info.spec.value_or(""));
    m.define(table.forward);
    try {
        m.save(file.string());
    } catch (const c10::Error& e) {
        throw InputError(file.string() + ": cannot write the policy file (" +
                         e.what_without_backtrace() + ")");
    }
}

} // namespace ltlens::policy
