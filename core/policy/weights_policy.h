#pragma once

#include "policy_file.h"

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace ltlens::policy {

// The weights-only policy format (docs/policy-files.md): a JSON header that names the model
// (an MLP or a capture-the-flag table) and its tensors, followed by the tensors' bytes. It holds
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
    struct Tensor {
        std::vector<int> shape;
        std::vector<float> values;         // float32 tensors
        std::vector<std::int32_t> indices; // int32 tensors
        bool isIndex = false;
    };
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
    struct CtfTable {
        int rows = 0, cols = 0, cells = 0;
        Tensor logits;    // [2 * cells * cells, 5]
        Tensor cellIndex; // int32 [rows * cols]
    };
    static WeightsPolicy fromMlp(PolicyInfo info, Mlp mlp);
    static WeightsPolicy fromCtfTable(PolicyInfo info, CtfTable table);

    // A capture-the-flag table's board, for the check against the experiment's map.
    const CtfTable* ctfTable() const { return m_kind == Kind::CtfTable ? &m_table : nullptr; }

private:
    enum class Kind { Mlp, CtfTable };
    void validate(const std::string& file) const;
    Eigen::MatrixXf mlpOutput(const ObservationBatch& obs) const;
    Eigen::MatrixXf cellsFeatures(const ObservationBatch& obs) const;

    PolicyInfo m_info;
    Kind m_kind = Kind::Mlp;
    Mlp m_mlp;
    CtfTable m_table;
};

} // namespace ltlens::policy
