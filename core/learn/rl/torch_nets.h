#pragma once
// Internal to core/learn and core/policy: includes torch. Never include from a public header.

#include <random>
#include <stop_token>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace ltlens::learn::nets {

// A plain multi-layer perceptron kept as tensors (weights stored [in, out]), so that it can be
// initialised from our own generator (no global torch RNG shared between jobs) and written out as
// TorchScript source.
struct Mlp {
    std::vector<torch::Tensor> weights; // [in, out]
    std::vector<torch::Tensor> biases;  // [out]
    bool relu = false;                  // hidden activation: relu, else tanh

    // Orthogonal initialisation as Stable-Baselines3 does it: gain sqrt(2) for hidden layers,
    // `outputGain` for the last; biases 0.
    // `stop` is checked before each layer (Cancelled): a 4096-wide layer's QR takes seconds.
    static Mlp create(const std::vector<int>& sizes, bool relu, double outputGain,
                      std::mt19937_64& rng, std::stop_token stop = {});
    torch::Tensor forward(const torch::Tensor& x) const;
    std::vector<torch::Tensor> parameters() const;
    Mlp clone() const; // deep copy, detached
    int inputs() const { return static_cast<int>(weights.front().size(0)); }
    int outputs() const { return static_cast<int>(weights.back().size(1)); }
};

// Polyak averaging: target <- (1 - tau) target + tau source.
void polyakUpdate(Mlp& target, const Mlp& source, double tau);

// Tensors filled from our generator (deterministic for a seed, independent of other jobs).
torch::Tensor standardNormal(std::int64_t rows, std::int64_t cols, std::mt19937_64& rng);

// Diagonal Gaussian, summed over the last dimension.
torch::Tensor gaussianLogProb(const torch::Tensor& mean, const torch::Tensor& logStd,
                              const torch::Tensor& x);
torch::Tensor gaussianEntropy(const torch::Tensor& logStd); // [B, d] -> [B]
// log-probability of a = tanh(u) when u ~ N(mean, std): the Gaussian's minus log|da/du|.
torch::Tensor squashedGaussianLogProb(const torch::Tensor& mean, const torch::Tensor& logStd,
                                      const torch::Tensor& u);
torch::Tensor categoricalEntropy(const torch::Tensor& logits);

// What an exported actor computes, for writing it as a TorchScript policy file.
struct ActorExport {
    std::string env;
    int obsDim = 0;
    bool discrete = true;
    int actionDim = 0;
    bool squash = false;
    std::string spec;
    std::string learner;  // "ppo" | "sac"
    Mlp actor;            // outputs logits, or mean (| log-std when stateDependentStd)
    torch::Tensor logStd; // [d] when the log-std is a parameter
    bool stateDependentStd = false;
    double logStdMin = -20.0, logStdMax = 2.0; // clamp of a state-dependent log-std
    // Input features computed from the observation before normalisation (RlTask::InputFeatures):
    // the body of `features(obs)`, empty for none. The network's input size is actor.inputs().
    std::string featuresName, featuresBody;
    int cellsRows = 0, cellsCols = 0; // "cells" features: the capture-the-flag board
    torch::Tensor obsMean, obsStd; // input normalisation, [actor.inputs()]
    double obsClip = 0.0;          // > 0: clamp normalised observations to [-clip, clip]
};

// A TorchScript module with the policy-file attributes whose forward takes raw observations.
torch::jit::Module exportActor(const ActorExport& actor);

// The input features as a function a learner calls while training: the same source the
// exported policy runs, so training and file cannot disagree.
class FeatureMap {
public:
    explicit FeatureMap(const std::string& body);
    torch::Tensor operator()(const torch::Tensor& obs) const;

private:
    std::shared_ptr<torch::jit::CompilationUnit> m_unit;
};

} // namespace ltlens::learn::nets
