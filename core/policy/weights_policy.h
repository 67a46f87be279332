#pragma once

#include "policy_file.h"

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ltlens::policy {

// One tensor of a weights-only file.
struct WeightsTensor {
    std::vector<int> shape;
    std::vector<float> values;         // float32 tensors
    std::vector<std::int32_t> indices; // int32 tensors
    bool isIndex = false;

    // InputError naming `file` and `what` unless the tensor has this shape and type.
    void requireShape(const std::vector<int>& expected, bool index, const std::string& file,
                      const std::string& what) const;
};

// A coordinate scaled to [0, 1] by (count - 1) back to its grid index, rounded as TorchScript's
// torch.round does (halves to even) and clamped to [0, count).
int gridIndex(float coordinate, float scale, int count);

// Reads the tensors a model header names ("logits": "t3"), checked against the file's data.
class WeightsTensorReader {
public:
    WeightsTensorReader(const std::string& file, const nlohmann::json& tensors,
                        std::string_view data)
        : m_file(file)
        , m_tensors(tensors)
        , m_data(data)
    {}
    // `field` names the model field in messages ("model.logits"); a missing `ref` is an error.
    WeightsTensor tensor(const nlohmann::json* ref, const std::string& field) const;

private:
    const std::string& m_file;
    const nlohmann::json& m_tensors;
    std::string_view m_data;
};

// A model kind of the weights-only format besides the MLP: an environment's own table over its
// enumerated states. The environment's folder implements it and the list of built-ins names it
// (weightsModelKinds), so that the format knows no environment.
class WeightsModel {
public:
    virtual ~WeightsModel() = default;
    // InputError naming `file` when the model does not fit the header's policy info.
    virtual void validate(const PolicyInfo& info, const std::string& file) const = 0;
    // Logits [B, action_dim] of valid observations.
    virtual Eigen::MatrixXd logits(const ObservationBatch& obs) const = 0;
    // The header's model object; `add` stores a tensor under a name and returns the name.
    using AddTensor = std::function<std::string(const std::string&, const WeightsTensor&)>;
    virtual nlohmann::json header(const AddTensor& add) const = 0;
    // An integer the model records about what it was made for (TorchScriptPolicy::modelAttribute).
    virtual std::optional<int> attribute(const std::string& /*name*/) const { return std::nullopt; }
};

struct WeightsModelKind {
    std::string type; // the header's model.type
    // InputError naming `file` and the field for a malformed model object.
    std::shared_ptr<const WeightsModel> (*parse)(const nlohmann::json& model,
                                                 const WeightsTensorReader& tensors,
                                                 const std::string& file) = nullptr;
};
// The model kinds environments add to the format (defined with the list of built-ins).
const std::vector<WeightsModelKind>& weightsModelKinds();

// The weights-only policy format (docs/policy-files.md): a JSON header that names the model
// (an MLP, or a model kind an environment adds: weightsModelKinds) and its tensors, followed by the tensors' bytes. It holds
// no code, so loading and evaluating one runs nothing from the file: ltlens computes the model
// itself, in float32 as LibTorch does.
//
//     ltlens-policy 1\n
//     <header size in bytes>\n
//     <header: JSON>
//     <tensor data: little-endian float32 / int32, at the offsets the header gives>
class WeightsPolicy {
public:
    static constexpr std::string_view kMagic = "ltlens-policy 1\n";
    static bool hasMagic(std::string_view firstBytes);

    // InputError naming `file` and the field for anything malformed, inconsistent or too large.
    static WeightsPolicy parse(std::string_view bytes, const std::string& file);
    std::string serialise() const;
    // serialise() into `file`; InputError naming it when it cannot be written.
    void write(const std::filesystem::path& file) const;

    const PolicyInfo& info() const { return m_info; }
    void setSpec(const std::string& spec);

    // Discrete: logits [B, n]. Gaussian: mean and log-std [B, d].
    Eigen::MatrixXd logits(const ObservationBatch& obs) const;
    GaussianBatch gaussian(const ObservationBatch& obs) const;

    // Building blocks for writers.
    using Tensor = WeightsTensor;
    struct Mlp {
        std::string activation = "tanh"; // tanh | relu
        std::vector<Tensor> weights;     // [in, out]
        std::vector<Tensor> biases;      // [out]
        Tensor obsMean, obsStd;          // [inputs]
        double obsClip = 0.0;            // > 0: clamp the normalised input
        bool stateDependentStd = false;  // gaussian: output = mean | log-std
        double logStdMin = -20.0, logStdMax = 2.0;
        Tensor logStd;                    // gaussian, state-independent: [d]
        int cellsRows = 0, cellsCols = 0; // > 0: capture-the-flag one-hot cells as input
    };
    static WeightsPolicy fromMlp(PolicyInfo info, Mlp mlp);
    static WeightsPolicy fromModel(PolicyInfo info, std::shared_ptr<const WeightsModel> model);

    // The environment's model, nullptr for an MLP.
    const WeightsModel* model() const { return m_model.get(); }

private:
    void validate(const std::string& file) const;
    Eigen::MatrixXf mlpOutput(const ObservationBatch& obs) const;
    Eigen::MatrixXf cellsFeatures(const ObservationBatch& obs) const;

    PolicyInfo m_info;
    Mlp m_mlp;
    std::shared_ptr<const WeightsModel> m_model; // set: not an MLP
};

} // namespace ltlens::policy
