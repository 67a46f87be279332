#include "state_table.h"

#include "table_script.h"
#include "util/errors.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace ltlens::policy {

namespace {

using json = nlohmann::json;

// States are observed as one float: beyond 2^24 float32 no longer holds every index.
constexpr int kMaxStates = 1 << 24;

[[noreturn]] void fail(const std::string& file, const std::string& message)
{
    throw InputError(file + ": " + message);
}

class StateTableModel : public WeightsModel {
public:
    int states = 0;
    WeightsTensor table; // log-probabilities [states, actions]

    void validate(const PolicyInfo& info, const std::string& file) const override
    {
        if (info.actionKind != ActionKind::Discrete || info.obsDim != 1)
            fail(file, "a state-table model has discrete actions and obs_dim 1 (the state index)");
        table.requireShape({states, info.actionDim}, false, file, "model.log_probabilities");
        for (float v : table.values)
            if (std::isnan(v))
                fail(file, "model.log_probabilities: holds NaN");
    }

    // Indices round as TorchScript's torch.round does and are clamped to the table, like the
    // TorchScript form's forward.
    Eigen::MatrixXd logits(const ObservationBatch& obs) const override
    {
        const auto actions = static_cast<Eigen::Index>(table.shape[1]);
        Eigen::MatrixXd out(obs.rows(), actions);
        for (Eigen::Index i = 0; i < obs.rows(); ++i) {
            const auto s = static_cast<std::size_t>(gridIndex(obs(i, 0), 1.0F, states));
            for (Eigen::Index a = 0; a < actions; ++a)
                out(i, a) = table.values[s * static_cast<std::size_t>(actions) +
                                         static_cast<std::size_t>(a)];
        }
        return out;
    }

    json header(const AddTensor& add) const override
    {
        return {{"type", kStateTableKind},
                {"states", states},
                {"log_probabilities", add("log_probabilities", table)}};
    }

    std::optional<int> attribute(const std::string& name) const override
    {
        return name == "states" ? std::optional<int>(states) : std::nullopt;
    }
};

constexpr const char* kTableForward = R"(
def forward(self, obs: Tensor) -> Tensor:
    idx = torch.clamp(torch.round(obs[:, 0]).long(), 0, self.states - 1)
    return self.logits[idx]
)";

PolicyInfo tableInfo(const std::filesystem::path& file, const std::string& env,
                     const Eigen::MatrixXd& logPolicy, const std::string& spec)
{
    PolicyInfo info;
    info.file = file.string();
    info.env = env;
    info.obsDim = 1;
    info.actionKind = ActionKind::Discrete;
    info.actionDim = static_cast<int>(logPolicy.cols());
    info.spec = spec.empty() ? std::nullopt : std::optional<std::string>(spec);
    return info;
}

} // namespace

std::shared_ptr<const WeightsModel> parseStateTableModel(const json& m,
                                                         const WeightsTensorReader& tensors,
                                                         const std::string& file)
{
    auto t = std::make_shared<StateTableModel>();
    const json& states = m.contains("states") ? m.at("states") : json();
    if (!states.is_number_integer() || states.get<std::int64_t>() < 1 ||
        states.get<std::int64_t>() > kMaxStates)
        fail(file, "model.states: expected an integer from 1 to " + std::to_string(kMaxStates));
    t->states = static_cast<int>(states.get<std::int64_t>());
    t->table = tensors.tensor(m.contains("log_probabilities") ? &m.at("log_probabilities") : nullptr,
                              "model.log_probabilities");
    return t;
}

void saveStateTablePolicy(const std::filesystem::path& file, const std::string& env,
                          const Eigen::MatrixXd& logPolicy, const std::string& spec,
                          TorchScriptPolicy::Format format)
{
    if (logPolicy.rows() > kMaxStates)
        fail(file.string(), "a table policy holds at most " + std::to_string(kMaxStates) +
                                " states, not " + std::to_string(logPolicy.rows()));
    const PolicyInfo info = tableInfo(file, env, logPolicy, spec);
    if (format == TorchScriptPolicy::Format::TorchScript) {
        TableScript script;
        script.moduleName = "LtlensStateTablePolicy";
        script.info = info;
        script.logPolicy = logPolicy;
        script.intAttributes = {{"states", logPolicy.rows()}};
        script.forward = kTableForward;
        return saveTableScript(file, script);
    }
    auto table = std::make_shared<StateTableModel>();
    table->states = static_cast<int>(logPolicy.rows());
    table->table.shape = {static_cast<int>(logPolicy.rows()), static_cast<int>(logPolicy.cols())};
    table->table.values.reserve(static_cast<std::size_t>(logPolicy.size()));
    for (Eigen::Index s = 0; s < logPolicy.rows(); ++s)
        for (Eigen::Index a = 0; a < logPolicy.cols(); ++a)
            table->table.values.push_back(
                static_cast<float>(std::max(logPolicy(s, a), kTableLogFloor)));
    WeightsPolicy::fromModel(info, std::move(table)).write(file);
}

std::optional<int> stateTableStates(const TorchScriptPolicy& policy)
{
    if (policy.info().obsDim != 1)
        return std::nullopt;
    return policy.modelAttribute("states");
}

Eigen::MatrixXd stateTableLogPolicy(const TorchScriptPolicy& policy, const std::string& env,
                                    int states, int actions)
{
    const std::string& file = policy.info().file;
    if (policy.info().env != env)
        fail(file, "the table policy is for environment '" + policy.info().env + "', not '" +
                       env + "'");
    const auto tableStates = stateTableStates(policy);
    if (!tableStates || *tableStates != states || policy.info().actionDim != actions)
        fail(file, "the table policy has " + std::to_string(tableStates.value_or(0)) + " states x " +
                       std::to_string(policy.info().actionDim) + " actions; the model has " +
                       std::to_string(states) + " x " + std::to_string(actions));
    ObservationBatch obs(states, 1);
    for (int s = 0; s < states; ++s)
        obs(s, 0) = static_cast<float>(s);
    return policy.logProbabilities(obs);
}

} // namespace ltlens::policy
