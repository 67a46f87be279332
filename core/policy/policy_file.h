#pragma once

#include "util/errors.h"

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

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

// A TorchScript file whose code uses an operation outside the allow-list, or defines code that
// runs while it loads (docs/policy-files.md). Loading it needs trust: --trust-policy-code, or the
// explorer's confirmation.
class UntrustedCodeError : public InputError {
public:
    UntrustedCodeError(const std::string& file, const std::string& problem);
    const std::string& file() const { return m_file; }
    // What the code does, without the file name and the advice.
    const std::string& problem() const { return m_problem; }

private:
    std::string m_file;
    std::string m_problem;
};

// Trust in policy code: for every file (the command line's --trust-policy-code), or for files
// with these exact contents (what the explorer's user confirmed). Process-wide.
void trustAllPolicyCode(bool trust);
void trustPolicyCodeOf(const std::filesystem::path& file);

using ObservationBatch = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Gaussian policies: per observation and action dimension, before any tanh squashing.
struct GaussianBatch {
    Eigen::MatrixXd mean;
    Eigen::MatrixXd logStd;
};

// A policy file: the weights-only format (weights_policy.h), or TorchScript (`torch.jit.save`),
// whose forward(obs [B, obs_dim]) returns logits [B, n] (discrete) or (mean, log_std) (Gaussian).
// Loading validates the attributes; every problem is an InputError that names the file and what
// differs. TorchScript code is checked before it runs (docs/policy-files.md): a file that needs
// trust it was not given throws UntrustedCodeError.
class TorchScriptPolicy {
public:
    static TorchScriptPolicy load(const std::filesystem::path& file);
    TorchScriptPolicy(TorchScriptPolicy&&) noexcept;
    TorchScriptPolicy& operator=(TorchScriptPolicy&&) noexcept;
    ~TorchScriptPolicy();

    const PolicyInfo& info() const;
    // An integer attribute of the policy's model in [0, 2^30], nullopt when it has none: a table
    // policy records what it was made for this way (the board of a grid, a number of states), so
    // that it is not applied to another.
    std::optional<int> modelAttribute(const std::string& name) const;
    bool isWeightsOnly() const;
    // Throws InputError unless the policy is for `env` with this observation size, action kind
    // and action count.
    void requireShape(const std::string& env, int obsDim, ActionKind kind, int actionDim) const;
    // Discrete policies: log-probabilities [B, n] (log-softmax of the logits), evaluated in
    // chunks with one batched forward each. InputError when the output has the wrong shape or
    // contains NaN.
    Eigen::MatrixXd logProbabilities(const ObservationBatch& obs) const;
    // Gaussian policies: mean and log-std [B, d], in chunks like logProbabilities.
    GaussianBatch gaussian(const ObservationBatch& obs) const;
    // Writes the policy in `format` (InputError naming the file on failure). The weights-only
    // format is open to policies ltlens trained and to weights-only files; TorchScript to
    // TorchScript policies.
    enum class Format { WeightsOnly, TorchScript };
    void save(const std::filesystem::path& file, Format format = Format::WeightsOnly) const;
    // The same, with the spec set to `spec` (the policy in memory is unchanged).
    void save(const std::filesystem::path& file, const std::string& spec,
              Format format = Format::WeightsOnly) const;

    // A module built in memory (by a learner), validated like a loaded file; `name` stands for
    // the file name in messages. Defined in torchscript_policy.cpp; callers include torch.
    static TorchScriptPolicy fromModule(const torch::jit::Module& module, const std::string& name);

private:
    TorchScriptPolicy();
    // The first call on a file's code, under tight memory and time limits.
    void probe() const;
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

std::string toString(ActionKind kind);

} // namespace ltlens::policy
