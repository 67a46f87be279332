// Exact tabular capture-the-flag policies (in both policy formats), and a policy's table over
// the model.
#include "env/ctf/ctf_policy.h"

#include "policy/table_script.h"
#include "util/errors.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace ltlens::policy {

namespace {

using json = nlohmann::json;

constexpr std::int64_t kMaxTableEntries = std::int64_t{1} << 28; // 1 GB of float32

[[noreturn]] void fail(const std::string& file, const std::string& message)
{
    throw InputError(file + ": " + message);
}

int positiveInt(const json& m, const char* name, const std::string& file, int max)
{
    const json& v = m.contains(name) ? m.at(name) : json();
    if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > max)
        fail(file, std::string("model.") + name + ": expected an integer from 1 to " +
                       std::to_string(max));
    return static_cast<int>(v.get<std::int64_t>());
}

class CtfTableModel : public WeightsModel {
public:
    int rows = 0, cols = 0, cells = 0;
    WeightsTensor table;     // logits [2 * cells * cells, 5]
    WeightsTensor cellIndex; // int32 [rows * cols]

    void validate(const PolicyInfo& info, const std::string& file) const override
    {
        if (info.actionKind != ActionKind::Discrete || info.obsDim != env::ctf::kObservationSize)
            fail(file, "a ctf-table model has discrete actions and obs_dim 5");
        if (static_cast<std::int64_t>(cells) * cells * 2 > kMaxTableEntries || cells > rows * cols)
            fail(file, "model.cells: " + std::to_string(cells) + " cells do not fit the " +
                           std::to_string(rows) + " x " + std::to_string(cols) + " board");
        table.requireShape({2 * cells * cells, info.actionDim}, false, file, "model.logits");
        cellIndex.requireShape({rows * cols}, true, file, "model.cell_index");
        for (std::int32_t c : cellIndex.indices)
            if (c < 0 || c >= cells)
                fail(file, "model.cell_index: holds " + std::to_string(c) + ", outside [0, " +
                               std::to_string(cells) + ")");
    }

    Eigen::MatrixXd logits(const ObservationBatch& obs) const override
    {
        const auto d = static_cast<int>(logitsColumns());
        Eigen::MatrixXd out(obs.rows(), d);
        const float rows1 = static_cast<float>(rows - 1), cols1 = static_cast<float>(cols - 1);
        for (Eigen::Index i = 0; i < obs.rows(); ++i) {
            const int br = gridIndex(obs(i, 0), rows1, rows), bc = gridIndex(obs(i, 1), cols1, cols);
            const int rr = gridIndex(obs(i, 2), rows1, rows), rc = gridIndex(obs(i, 3), cols1, cols);
            const std::int64_t bi = cellIndex.indices[static_cast<std::size_t>(br * cols + bc)];
            const std::int64_t ri = cellIndex.indices[static_cast<std::size_t>(rr * cols + rc)];
            const std::int64_t dead = obs(i, 4) < 0.5F ? 1 : 0;
            const std::int64_t state = dead * cells * cells + bi * cells + ri;
            for (int a = 0; a < d; ++a)
                out(i, a) = table.values[static_cast<std::size_t>(state * d + a)];
        }
        return out;
    }

    json header(const AddTensor& add) const override
    {
        return {{"type", "ctf-table"},
                {"rows", rows},
                {"cols", cols},
                {"cells", cells},
                {"logits", add("logits", table)},
                {"cell_index", add("cell_index", cellIndex)}};
    }

    std::optional<int> attribute(const std::string& name) const override
    {
        if (name == "rows")
            return rows;
        if (name == "cols")
            return cols;
        if (name == "cells")
            return cells;
        return std::nullopt;
    }

private:
    std::size_t logitsColumns() const { return table.shape.size() == 2 ? table.shape[1] : 0; }
};

std::vector<std::int64_t> cellIndexOf(const env::ctf::Map& map)
{
    std::vector<std::int64_t> index;
    for (int r = 0; r < map.rows(); ++r)
        for (int c = 0; c < map.cols(); ++c)
            index.push_back(std::max(0, map.cellIndex({r, c})));
    return index;
}

PolicyInfo tableInfo(const std::filesystem::path& file, const std::string& spec)
{
    PolicyInfo info;
    info.file = file.string();
    info.env = "ctf";
    info.obsDim = env::ctf::kObservationSize;
    info.actionKind = ActionKind::Discrete;
    info.actionDim = env::ctf::kActionCount;
    info.spec = spec.empty() ? std::nullopt : std::optional<std::string>(spec);
    return info;
}

void saveWeightsTable(const std::filesystem::path& file, const env::ctf::CtfModel& model,
                      const Eigen::MatrixXd& logPolicy, const std::string& spec)
{
    const auto& map = model.map();
    auto table = std::make_shared<CtfTableModel>();
    table->rows = map.rows();
    table->cols = map.cols();
    table->cells = model.cellCount();
    table->table.shape = {static_cast<int>(logPolicy.rows()), static_cast<int>(logPolicy.cols())};
    for (Eigen::Index s = 0; s < logPolicy.rows(); ++s)
        for (Eigen::Index a = 0; a < logPolicy.cols(); ++a)
            table->table.values.push_back(
                static_cast<float>(std::max(logPolicy(s, a), kTableLogFloor)));
    table->cellIndex.isIndex = true;
    table->cellIndex.shape = {map.rows() * map.cols()};
    for (std::int64_t c : cellIndexOf(map))
        table->cellIndex.indices.push_back(static_cast<std::int32_t>(c));
    WeightsPolicy::fromModel(tableInfo(file, spec), std::move(table)).write(file);
}

// forward decodes the observation ([blue row, blue col, red row, red col] / (size - 1), red
// alive) to the state's row, rounding as CtfTableModel::logits does.
constexpr const char* kTableForward = R"(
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
)";

} // namespace

std::shared_ptr<const WeightsModel> parseCtfTableModel(const json& m,
                                                       const WeightsTensorReader& tensors,
                                                       const std::string& file)
{
    auto t = std::make_shared<CtfTableModel>();
    t->rows = positiveInt(m, "rows", file, 1024);
    t->cols = positiveInt(m, "cols", file, 1024);
    t->cells = positiveInt(m, "cells", file, 1 << 20);
    t->table = tensors.tensor(m.contains("logits") ? &m.at("logits") : nullptr, "model.logits");
    t->cellIndex = tensors.tensor(m.contains("cell_index") ? &m.at("cell_index") : nullptr,
                                  "model.cell_index");
    return t;
}

void saveCtfTablePolicy(const std::filesystem::path& file, const env::ctf::CtfModel& model,
                        const Eigen::MatrixXd& logPolicy, const std::string& spec,
                        TorchScriptPolicy::Format format)
{
    if (format == TorchScriptPolicy::Format::WeightsOnly)
        return saveWeightsTable(file, model, logPolicy, spec);
    const auto& map = model.map();
    TableScript script;
    script.moduleName = "LtlensCtfTablePolicy";
    script.info = tableInfo(file, spec);
    script.logPolicy = logPolicy;
    script.indexBuffers = {{"cell_index", cellIndexOf(map)}};
    script.intAttributes = {
        {"rows", map.rows()}, {"cols", map.cols()}, {"cells", model.cellCount()}};
    script.forward = kTableForward;
    saveTableScript(file, script);
}

Eigen::MatrixXd ctfLogPolicy(const TorchScriptPolicy& policy, const env::ctf::CtfModel& model)
{
    policy.requireShape("ctf", env::ctf::kObservationSize, ActionKind::Discrete,
                        env::ctf::kActionCount);
    // A table decodes observations by its own board: on another map it would answer for
    // whatever state the coordinates round to.
    const auto rows = policy.modelAttribute("rows"), cols = policy.modelAttribute("cols"),
               cells = policy.modelAttribute("cells");
    if (rows && cols && cells) {
        const auto& map = model.map();
        if (*rows != map.rows() || *cols != map.cols() || *cells != model.cellCount())
            throw InputError(policy.info().file + ": the table policy is for a " +
                             std::to_string(*rows) + " x " + std::to_string(*cols) +
                             " board with " + std::to_string(*cells) +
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
