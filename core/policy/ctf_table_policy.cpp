// Exact tabular capture-the-flag policies, and a policy's table over the model.
#include "env/ctf/ctf_model.h"
#include "policy_file.h"
#include "util/errors.h"
#include "weights_policy.h"

#include <torch/script.h>

namespace ltlens::policy {

namespace {

// Log-probabilities below this are written as it: float32 keeps them, and exp() of it is 0.
constexpr double kLogFloor = -80.0;

void saveWeightsTable(const std::filesystem::path& file, const env::ctf::CtfModel& model,
                      const Eigen::MatrixXd& logPolicy, const std::string& spec)
{
    const auto& map = model.map();
    PolicyInfo info;
    info.file = file.string();
    info.env = "ctf";
    info.obsDim = env::ctf::kObservationSize;
    info.actionKind = ActionKind::Discrete;
    info.actionDim = env::ctf::kActionCount;
    WeightsPolicy::CtfTable table;
    table.rows = map.rows();
    table.cols = map.cols();
    table.cells = model.cellCount();
    table.logits.shape = {static_cast<int>(logPolicy.rows()), static_cast<int>(logPolicy.cols())};
    for (Eigen::Index s = 0; s < logPolicy.rows(); ++s)
        for (Eigen::Index a = 0; a < logPolicy.cols(); ++a)
            table.logits.values.push_back(static_cast<float>(std::max(logPolicy(s, a), kLogFloor)));
    table.cellIndex.isIndex = true;
    table.cellIndex.shape = {map.rows() * map.cols()};
    for (int r = 0; r < map.rows(); ++r)
        for (int c = 0; c < map.cols(); ++c)
            table.cellIndex.indices.push_back(std::max(0, map.cellIndex({r, c})));
    auto policy = WeightsPolicy::fromCtfTable(std::move(info), std::move(table));
    policy.setSpec(spec);
    policy.write(file);
}

} // namespace

void saveCtfTablePolicy(const std::filesystem::path& file, const env::ctf::CtfModel& model,
                        const Eigen::MatrixXd& logPolicy, const std::string& spec,
                        TorchScriptPolicy::Format format)
{
    if (format == TorchScriptPolicy::Format::WeightsOnly)
        return saveWeightsTable(file, model, logPolicy, spec);
    using namespace torch::jit;
    const auto& map = model.map();
    Module m("LtlensCtfTablePolicy");
    auto logits = torch::empty({logPolicy.rows(), logPolicy.cols()}, torch::kFloat32);
    for (Eigen::Index s = 0; s < logPolicy.rows(); ++s)
        for (Eigen::Index a = 0; a < logPolicy.cols(); ++a)
            logits[s][a] = static_cast<float>(std::max(logPolicy(s, a), kLogFloor));
    auto cellIndex = torch::empty({map.rows() * map.cols()}, torch::kInt64);
    for (int r = 0; r < map.rows(); ++r)
        for (int c = 0; c < map.cols(); ++c)
            cellIndex[r * map.cols() + c] =
                static_cast<int64_t>(std::max(0, map.cellIndex({r, c})));
    m.register_buffer("logits", logits);
    m.register_buffer("cell_index", cellIndex);
    m.register_attribute("rows", c10::IntType::get(), static_cast<int64_t>(map.rows()));
    m.register_attribute("cols", c10::IntType::get(), static_cast<int64_t>(map.cols()));
    m.register_attribute("cells", c10::IntType::get(), static_cast<int64_t>(model.cellCount()));
    m.register_attribute("ltlens_env", c10::StringType::get(), std::string("ctf"));
    m.register_attribute("obs_dim", c10::IntType::get(),
                         static_cast<int64_t>(env::ctf::kObservationSize));
    m.register_attribute("action_kind", c10::StringType::get(), std::string("discrete"));
    m.register_attribute("action_dim", c10::IntType::get(),
                         static_cast<int64_t>(env::ctf::kActionCount));
    m.register_attribute("squash", c10::BoolType::get(), false);
    m.register_attribute("spec", c10::StringType::get(), spec);
    m.define(R"(
def forward(self, obs: Tensor) -> Tensor:
    rows1 = float(self.rows - 1)
    cols1 = float(self.cols - 1)
    br = torch.clamp(torch.round(obs[:, 0] * rows1).long(), 0, self.rows - 1)
    bc = torch.clamp(torch.round(obs[:, 1] * cols1).long(), 0, self.cols - 1)
    rr = torch.clamp(torch.round(obs[:, 2] * rows1).long(), 0, self.rows - 1)
    rc = torch.clamp(torch.round(obs[:, 3] * cols1).long(), 0, self.cols - 1)
    bi = self.cell_index[br * self.cols + bc]
    ri = self.cell_index[rr * self.cols + rc]
    dead = (obs[:, 4] < 0.5).long()
    idx = dead * (self.cells * self.cells) + bi * self.cells + ri
    return self.logits[idx]
)");
    try {
        m.save(file.string());
    } catch (const c10::Error& e) {
        throw InputError(file.string() + ": cannot write the policy file (" +
                         e.what_without_backtrace() + ")");
    }
}

Eigen::MatrixXd ctfLogPolicy(const TorchScriptPolicy& policy, const env::ctf::CtfModel& model)
{
    policy.requireShape("ctf", env::ctf::kObservationSize, ActionKind::Discrete,
                        env::ctf::kActionCount);
    // A table decodes observations by its own board: on another map it would answer for
    // whatever state the coordinates round to.
    if (const auto board = policy.tableBoard()) {
        const auto& map = model.map();
        if (board->rows != map.rows() || board->cols != map.cols() ||
            board->cells != model.cellCount())
            throw InputError(policy.info().file + ": the table policy is for a " +
                             std::to_string(board->rows) + " x " + std::to_string(board->cols) +
                             " board with " + std::to_string(board->cells) +
                             " free cells; the experiment's map is " + std::to_string(map.rows()) +
                             " x " + std::to_string(map.cols()) + " with " +
                             std::to_string(model.cellCount()));
    }
    ObservationBatch obs(model.stateCount(), env::ctf::kObservationSize);
    for (int s = 0; s < model.stateCount(); ++s)
        env::ctf::encodeObservation(
            model, model.state(s), std::span<float>(obs.row(s).data(), env::ctf::kObservationSize));
    return policy.logProbabilities(obs);
}

} // namespace ltlens::policy
