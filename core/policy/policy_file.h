#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace ltlens::env::ctf {
class CtfModel;
}

namespace torch::jit {
struct Module;
}

namespace ltlens::policy {

enum class ActionKind { Discrete, Gaussian };

// The attributes every ltlens policy file carries (docs/policy-files.md).
struct PolicyInfo {
    std::string file;
    std::string env; // ltlens_env
    int obsDim = 0;  // obs_dim
    ActionKind actionKind = ActionKind::Discrete;
    int actionDim = 0; // discrete: number of actions; gaussian: dimensions
    bool squash = false;
    std::optional<std::string> spec;
    std::string learner;  // ltlens_learner when ltlens trained it ("ppo", "sac"), else empty
    std::string features; // ltlens_features: the input features it computes ("cells"), or empty
};

using ObservationBatch = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Gaussian policies: per observation and action dimension, before any tanh squashing.
struct GaussianBatch {
    Eigen::MatrixXd mean;
    Eigen::MatrixXd logStd;
};

// A TorchScript policy (`torch.jit.save` format): forward(obs [B, obs_dim]) returns logits
// [B, n] (discrete) or (mean, log_std) (Gaussian). Loading validates the attributes; every
// problem is an InputError that names the file and what differs.
class TorchScriptPolicy {
public:
    static TorchScriptPolicy load(const std::filesystem::path& file);
    TorchScriptPolicy(TorchScriptPolicy&&) noexcept;
    TorchScriptPolicy& operator=(TorchScriptPolicy&&) noexcept;
    ~TorchScriptPolicy();

    const PolicyInfo& info() const;
    // Throws InputError unless the policy is for `env` with this observation size, action kind
    // and action count.
    void requireShape(const std::string& env, int obsDim, ActionKind kind, int actionDim) const;
    // Discrete policies: log-probabilities [B, n] (log-softmax of the logits), evaluated in
    // chunks with one batched forward each. InputError when the output has the wrong shape or
    // contains NaN.
    Eigen::MatrixXd logProbabilities(const ObservationBatch& obs) const;
    // Gaussian policies: mean and log-std [B, d], in chunks like logProbabilities.
    GaussianBatch gaussian(const ObservationBatch& obs) const;
    // Writes the module as `torch.jit.save` would (InputError naming the file on failure).
    void save(const std::filesystem::path& file) const;
    // The same, with the spec attribute set to `spec` (the policy in memory is unchanged).
    void save(const std::filesystem::path& file, const std::string& spec) const;

    // A module built in memory (by a learner), validated like a loaded file; `name` stands for
    // the file name in messages. Defined in torchscript_policy.cpp; callers include torch.
    static TorchScriptPolicy fromModule(const torch::jit::Module& module, const std::string& name);

private:
    TorchScriptPolicy();
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

// Writes an exact tabular capture-the-flag policy as TorchScript: forward decodes the
// observation to a state and returns that state's row of logits. Loadable by
// TorchScriptPolicy::load and by Python's torch.jit.load.
void saveCtfTablePolicy(const std::filesystem::path& file, const env::ctf::CtfModel& model,
                        const Eigen::MatrixXd& logPolicy, const std::string& spec);

// Log-probabilities of a policy file on every state of the capture-the-flag model.
Eigen::MatrixXd ctfLogPolicy(const TorchScriptPolicy& policy, const env::ctf::CtfModel& model);

std::string toString(ActionKind kind);

} // namespace ltlens::policy
