// The weights-only policy format: reading, checking, evaluating and writing.
#include "weights_policy.h"

#include "util/errors.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

namespace ltlens::policy {

using json = nlohmann::json;

namespace {

constexpr std::size_t kMaxHeaderBytes = 1u << 20;
constexpr std::int64_t kMaxTensorElements = std::int64_t{1} << 28; // 1 GB of float32
constexpr int kMaxLayers = 64;

[[noreturn]] void fail(const std::string& file, const std::string& message)
{
    throw InputError(file + ": " + message);
}

template <class T>
T field(const json& j, const char* name, const std::string& file, const std::string& where)
{
    const std::string path = where.empty() ? name : where + "." + name;
    if (!j.contains(name))
        fail(file, path + ": missing required field");
    try {
        return j.at(name).get<T>();
    } catch (const json::exception&) {
        fail(file, path + ": has the wrong type");
    }
}

int positiveInt(const json& j, const char* name, const std::string& file, const std::string& where,
                int max)
{
    const json& v = j.contains(name) ? j.at(name) : json();
    if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > max)
        fail(file, where + "." + name + ": expected an integer from 1 to " + std::to_string(max));
    return static_cast<int>(v.get<std::int64_t>());
}

PolicyInfo readInfo(const json& h, const std::string& file)
{
    PolicyInfo info;
    info.file = file;
    info.env = field<std::string>(h, "ltlens_env", file, "");
    info.obsDim = positiveInt(h, "obs_dim", file, "header", 1 << 20);
    const auto kind = field<std::string>(h, "action_kind", file, "");
    if (kind != "discrete" && kind != "gaussian")
        fail(file, "action_kind is '" + kind + "'; expected 'discrete' or 'gaussian'");
    info.actionKind = kind == "discrete" ? ActionKind::Discrete : ActionKind::Gaussian;
    info.actionDim = positiveInt(h, "action_dim", file, "header", 1 << 16);
    info.squash = h.contains("squash") ? field<bool>(h, "squash", file, "") : false;
    if (h.contains("spec") && !field<std::string>(h, "spec", file, "").empty())
        info.spec = field<std::string>(h, "spec", file, "");
    if (h.contains("learner"))
        info.learner = field<std::string>(h, "learner", file, "");
    if (h.contains("features"))
        info.features = field<std::string>(h, "features", file, "");
    return info;
}

json tensorJson(const WeightsPolicy::Tensor& t, std::uint64_t offset)
{
    return {{"dtype", t.isIndex ? "int32" : "float32"}, {"shape", t.shape}, {"offset", offset}};
}

} // namespace

WeightsTensor WeightsTensorReader::tensor(const json* refPtr, const std::string& field) const
{
    const std::string& file = m_file;
    const json& tensors = m_tensors;
    const std::string_view data = m_data;
    const json ref = refPtr ? *refPtr : json();
    if (!ref.is_string())
        fail(file, field + ": expected the name of a tensor");
    const std::string name = ref.get<std::string>();
    if (!tensors.contains(name))
        fail(file, field + ": no tensor '" + name + "' in the header's tensors");
    const json& t = tensors.at(name);
    const std::string where = "tensors." + name;
    if (!t.is_object() || !t.contains("dtype") || !t.contains("shape") || !t.contains("offset"))
        fail(file, where + ": expected an object with dtype, shape and offset");
    const json& dtype = t.at("dtype");
    if (!dtype.is_string() || (dtype != "float32" && dtype != "int32"))
        fail(file, where + ".dtype: expected 'float32' or 'int32'");
    WeightsTensor out;
    out.isIndex = dtype == "int32";
    const json& shape = t.at("shape");
    if (!shape.is_array() || shape.empty() || shape.size() > 2)
        fail(file, where + ".shape: expected one or two sizes");
    std::int64_t elements = 1;
    for (const json& s : shape) {
        if (!s.is_number_integer() || s.get<std::int64_t>() < 1 ||
            s.get<std::int64_t>() > kMaxTensorElements)
            fail(file, where + ".shape: sizes must be integers from 1 to " +
                           std::to_string(kMaxTensorElements));
        elements *= s.get<std::int64_t>();
        if (elements > kMaxTensorElements)
            fail(file, where + ".shape: more than " + std::to_string(kMaxTensorElements) +
                           " elements");
        out.shape.push_back(static_cast<int>(s.get<std::int64_t>()));
    }
    const json& offset = t.at("offset");
    if (!offset.is_number_unsigned())
        fail(file, where + ".offset: expected a byte offset (a non-negative integer)");
    const auto begin = offset.get<std::uint64_t>();
    const auto bytes = static_cast<std::uint64_t>(elements) * 4u;
    if (begin > data.size() || bytes > data.size() - begin)
        fail(file, where + ": its " + std::to_string(bytes) + " bytes at offset " +
                       std::to_string(begin) + " run past the end of the file's " +
                       std::to_string(data.size()) + " bytes of tensor data");
    const char* p = data.data() + begin;
    if (out.isIndex) {
        out.indices.resize(static_cast<std::size_t>(elements));
        std::memcpy(out.indices.data(), p, bytes);
    } else {
        out.values.resize(static_cast<std::size_t>(elements));
        std::memcpy(out.values.data(), p, bytes);
        for (float v : out.values)
            if (!std::isfinite(v))
                fail(file, where + ": holds a value that is not finite");
    }
    return out;
}

bool WeightsPolicy::hasMagic(std::string_view firstBytes)
{
    return firstBytes.substr(0, kMagic.size()) == kMagic;
}

WeightsPolicy WeightsPolicy::parse(std::string_view bytes, const std::string& file)
{
    if (!hasMagic(bytes))
        fail(file, "not a weights-only policy file (it does not start with 'ltlens-policy 1')");
    std::string_view rest = bytes.substr(kMagic.size());
    const auto newline = rest.find('\n');
    if (newline == std::string_view::npos || newline == 0 || newline > 8)
        fail(file, "line 2: expected the header's size in bytes");
    std::size_t headerSize = 0;
    for (char c : rest.substr(0, newline)) {
        if (c < '0' || c > '9')
            fail(file, "line 2: expected the header's size in bytes");
        headerSize = headerSize * 10 + static_cast<std::size_t>(c - '0');
    }
    rest = rest.substr(newline + 1);
    if (headerSize > kMaxHeaderBytes || headerSize > rest.size())
        fail(file, "line 2: a header of " + std::to_string(headerSize) + " bytes does not fit (" +
                       std::to_string(rest.size()) + " bytes follow; at most " +
                       std::to_string(kMaxHeaderBytes) + ")");
    json h;
    try {
        h = json::parse(rest.substr(0, headerSize));
    } catch (const json::exception& e) {
        fail(file, std::string("the header is not valid JSON (") + e.what() + ")");
    }
    if (!h.is_object() || !h.contains("model") || !h.at("model").is_object() ||
        !h.contains("tensors") || !h.at("tensors").is_object())
        fail(file, "the header needs the objects 'model' and 'tensors'");
    WeightsPolicy p;
    p.m_info = readInfo(h, file);
    const WeightsTensorReader reader(file, h.at("tensors"), rest.substr(headerSize));
    const json& m = h.at("model");
    const auto type = field<std::string>(m, "type", file, "model");
    if (type == "mlp") {
        auto& mlp = p.m_mlp;
        mlp.activation = field<std::string>(m, "activation", file, "model");
        const json& layers = m.contains("layers") ? m.at("layers") : json();
        if (!layers.is_array() || layers.empty() || layers.size() > kMaxLayers)
            fail(file, "model.layers: expected 1 to " + std::to_string(kMaxLayers) +
                           " [weight, bias] pairs");
        for (std::size_t k = 0; k < layers.size(); ++k) {
            const std::string where = "model.layers[" + std::to_string(k) + "]";
            if (!layers[k].is_array() || layers[k].size() != 2)
                fail(file, where + ": expected [weight, bias]");
            mlp.weights.push_back(reader.tensor(&layers[k][0], where));
            mlp.biases.push_back(reader.tensor(&layers[k][1], where));
        }
        mlp.obsMean = reader.tensor(m.contains("obs_mean") ? &m.at("obs_mean") : nullptr,
                                    "model.obs_mean");
        mlp.obsStd =
            reader.tensor(m.contains("obs_std") ? &m.at("obs_std") : nullptr, "model.obs_std");
        if (m.contains("obs_clip"))
            mlp.obsClip = field<double>(m, "obs_clip", file, "model");
        if (m.contains("cells")) {
            const json& c = m.at("cells");
            if (!c.is_object())
                fail(file, "model.cells: expected {\"rows\": R, \"cols\": C}");
            mlp.cellsRows = positiveInt(c, "rows", file, "model.cells", 1024);
            mlp.cellsCols = positiveInt(c, "cols", file, "model.cells", 1024);
        }
        if (p.m_info.actionKind == ActionKind::Gaussian) {
            const json& ls = m.contains("log_std") ? m.at("log_std") : json();
            if (ls.is_object()) {
                mlp.stateDependentStd = true;
                mlp.logStdMin = field<double>(ls, "min", file, "model.log_std");
                mlp.logStdMax = field<double>(ls, "max", file, "model.log_std");
            } else {
                mlp.logStd = reader.tensor(&ls, "model.log_std");
            }
        }
    } else {
        std::string known = "mlp";
        for (const auto& kind : weightsModelKinds()) {
            known += ", " + kind.type;
            if (kind.type == type)
                p.m_model = kind.parse(m, reader, file);
        }
        if (!p.m_model)
            fail(file, "model.type: unknown model '" + type + "' (known: " + known + ")");
    }
    p.validate(file);
    return p;
}

void WeightsTensor::requireShape(const std::vector<int>& expected, bool index,
                                 const std::string& file, const std::string& what) const
{
    const auto text = [](const std::vector<int>& s) {
        std::string out = "[";
        for (std::size_t k = 0; k < s.size(); ++k)
            out += (k ? ", " : "") + std::to_string(s[k]);
        return out + "]";
    };
    if (shape != expected)
        fail(file, what + " has shape " + text(shape) + ", expected " + text(expected));
    if (isIndex != index)
        fail(file, what + " must be " + (index ? "int32" : "float32"));
}

namespace {

void requireShape(const WeightsPolicy::Tensor& t, const std::vector<int>& shape, bool index,
                  const std::string& file, const std::string& what)
{
    t.requireShape(shape, index, file, what);
}

} // namespace

void WeightsPolicy::validate(const std::string& file) const
{
    const int d = m_info.actionDim;
    if (m_model) {
        m_model->validate(m_info, file);
        return;
    }
    const auto& m = m_mlp;
    if (m.activation != "tanh" && m.activation != "relu")
        fail(file,
             "model.activation: unknown activation '" + m.activation + "' (known: tanh, relu)");
    if (m.cellsRows > 0 && m_info.obsDim != 5)
        fail(file, "model.cells: one-hot cells are capture-the-flag features (obs_dim 5)");
    int inputs = m.cellsRows > 0 ? 2 * m.cellsRows * m.cellsCols + 6 : m_info.obsDim;
    requireShape(m.obsMean, {inputs}, false, file, "model.obs_mean");
    requireShape(m.obsStd, {inputs}, false, file, "model.obs_std");
    for (float s : m.obsStd.values)
        if (!(s > 0.0F))
            fail(file, "model.obs_std: every entry must be positive");
    if (!(m.obsClip >= 0.0) || !std::isfinite(m.obsClip))
        fail(file, "model.obs_clip: expected a number >= 0");
    for (std::size_t k = 0; k < m.weights.size(); ++k) {
        const std::string where = "model.layers[" + std::to_string(k) + "]";
        const auto& w = m.weights[k];
        if (w.shape.size() != 2 || w.shape[0] != inputs)
            fail(file, where + ": the weight must have shape [" + std::to_string(inputs) + ", n]");
        requireShape(w, {inputs, w.shape[1]}, false, file, where + " weight");
        requireShape(m.biases[k], {w.shape[1]}, false, file, where + " bias");
        inputs = w.shape[1];
    }
    const bool gaussian = m_info.actionKind == ActionKind::Gaussian;
    const int outputs = gaussian && m.stateDependentStd ? 2 * d : d;
    if (inputs != outputs)
        fail(file, "model.layers: the last layer has " + std::to_string(inputs) +
                       " outputs, the policy needs " + std::to_string(outputs));
    if (gaussian && !m.stateDependentStd)
        requireShape(m.logStd, {d}, false, file, "model.log_std");
    if (gaussian && m.stateDependentStd &&
        !(m.logStdMin < m.logStdMax && std::isfinite(m.logStdMin) && std::isfinite(m.logStdMax)))
        fail(file, "model.log_std: min must be below max");
}

int gridIndex(float coordinate, float scale, int count)
{
    // torch.round: halves to even, as nearbyint in the default rounding mode.
    const float r = std::nearbyint(coordinate * scale);
    if (std::isnan(r))
        return 0;
    return std::clamp(static_cast<int>(std::clamp(r, -1.0F, static_cast<float>(count))), 0,
                      count - 1);
}

namespace {

using MatrixRowF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;


Eigen::Map<const MatrixRowF> view(const WeightsPolicy::Tensor& t)
{
    return {t.values.data(), t.shape[0], t.shape.size() > 1 ? t.shape[1] : 1};
}

Eigen::Map<const Eigen::RowVectorXf> row(const WeightsPolicy::Tensor& t)
{
    return {t.values.data(), static_cast<Eigen::Index>(t.values.size())};
}

} // namespace

// The "cells" input features of capture-the-flag's PPO actors, as their TorchScript computes
// them: one-hot cells of blue and red, red alive, and red's offset from blue.
Eigen::MatrixXf WeightsPolicy::cellsFeatures(const ObservationBatch& obs) const
{
    const int rows = m_mlp.cellsRows, cols = m_mlp.cellsCols, cells = rows * cols;
    const float rowScale = static_cast<float>(std::max(rows - 1, 1));
    const float colScale = static_cast<float>(std::max(cols - 1, 1));
    Eigen::MatrixXf x = Eigen::MatrixXf::Zero(obs.rows(), 2 * cells + 6);
    for (Eigen::Index i = 0; i < obs.rows(); ++i) {
        const int br = gridIndex(obs(i, 0), rowScale, rows),
                  bc = gridIndex(obs(i, 1), colScale, cols);
        const int rr = gridIndex(obs(i, 2), rowScale, rows),
                  rc = gridIndex(obs(i, 3), colScale, cols);
        x(i, br * cols + bc) = 1.0F;
        x(i, cells + rr * cols + rc) = 1.0F;
        x(i, 2 * cells) = obs(i, 4);
        const float dr = static_cast<float>(rr - br) / rowScale;
        const float dc = static_cast<float>(rc - bc) / colScale;
        x(i, 2 * cells + 1) = dr;
        x(i, 2 * cells + 2) = dc;
        x(i, 2 * cells + 3) = std::abs(dr);
        x(i, 2 * cells + 4) = std::abs(dc);
        x(i, 2 * cells + 5) =
            static_cast<float>(std::abs(rr - br) + std::abs(rc - bc)) / (rowScale + colScale);
    }
    return x;
}

Eigen::MatrixXf WeightsPolicy::mlpOutput(const ObservationBatch& obs) const
{
    const auto& m = m_mlp;
    Eigen::MatrixXf x = m.cellsRows > 0 ? cellsFeatures(obs) : Eigen::MatrixXf(obs);
    x = ((x.rowwise() - row(m.obsMean)).array().rowwise() / row(m.obsStd).array()).matrix();
    if (m.obsClip > 0.0) {
        const auto clip = static_cast<float>(m.obsClip);
        x = x.cwiseMax(-clip).cwiseMin(clip);
    }
    for (std::size_t k = 0; k < m.weights.size(); ++k) {
        Eigen::MatrixXf y = x * view(m.weights[k]);
        y.rowwise() += row(m.biases[k]);
        if (k + 1 < m.weights.size())
            y = m.activation == "relu" ? Eigen::MatrixXf(y.cwiseMax(0.0F))
                                       : Eigen::MatrixXf(y.array().tanh().matrix());
        x = std::move(y);
    }
    return x;
}

Eigen::MatrixXd WeightsPolicy::logits(const ObservationBatch& obs) const
{
    if (obs.cols() != m_info.obsDim)
        fail(m_info.file, "observations have " + std::to_string(obs.cols()) +
                              " columns, the policy expects " + std::to_string(m_info.obsDim));
    if (m_model)
        return m_model->logits(obs);
    return mlpOutput(obs).cast<double>();
}

GaussianBatch WeightsPolicy::gaussian(const ObservationBatch& obs) const
{
    if (obs.cols() != m_info.obsDim)
        fail(m_info.file, "observations have " + std::to_string(obs.cols()) +
                              " columns, the policy expects " + std::to_string(m_info.obsDim));
    const auto& m = m_mlp;
    const Eigen::MatrixXf out = mlpOutput(obs);
    const int d = m_info.actionDim;
    GaussianBatch g;
    g.mean = out.leftCols(d).cast<double>();
    if (m.stateDependentStd) {
        const auto lo = static_cast<float>(m.logStdMin), hi = static_cast<float>(m.logStdMax);
        g.logStd = out.rightCols(d).cwiseMax(lo).cwiseMin(hi).cast<double>();
    } else {
        g.logStd = row(m.logStd).cast<double>().replicate(obs.rows(), 1);
    }
    return g;
}

void WeightsPolicy::setSpec(const std::string& spec)
{
    m_info.spec = spec.empty() ? std::nullopt : std::optional<std::string>(spec);
}

WeightsPolicy WeightsPolicy::fromMlp(PolicyInfo info, Mlp mlp)
{
    WeightsPolicy p;
    p.m_info = std::move(info);
    p.m_mlp = std::move(mlp);
    p.validate(p.m_info.file);
    return p;
}

WeightsPolicy WeightsPolicy::fromModel(PolicyInfo info, std::shared_ptr<const WeightsModel> model)
{
    WeightsPolicy p;
    p.m_info = std::move(info);
    p.m_model = std::move(model);
    p.validate(p.m_info.file);
    return p;
}

std::string WeightsPolicy::serialise() const
{
    json tensors = json::object();
    std::string data;
    const auto add = [&](const std::string& name, const Tensor& t) {
        tensors[name] = tensorJson(t, data.size());
        const char* p = t.isIndex ? reinterpret_cast<const char*>(t.indices.data())
                                  : reinterpret_cast<const char*>(t.values.data());
        data.append(p, (t.isIndex ? t.indices.size() : t.values.size()) * 4u);
        return name;
    };
    json model;
    if (m_model) {
        model = m_model->header(add);
    } else {
        const auto& m = m_mlp;
        json layers = json::array();
        for (std::size_t k = 0; k < m.weights.size(); ++k)
            layers.push_back({add("w" + std::to_string(k), m.weights[k]),
                              add("b" + std::to_string(k), m.biases[k])});
        model = {{"type", "mlp"},
                 {"activation", m.activation},
                 {"layers", layers},
                 {"obs_mean", add("obs_mean", m.obsMean)},
                 {"obs_std", add("obs_std", m.obsStd)},
                 {"obs_clip", m.obsClip}};
        if (m.cellsRows > 0)
            model["cells"] = {{"rows", m.cellsRows}, {"cols", m.cellsCols}};
        if (m_info.actionKind == ActionKind::Gaussian)
            model["log_std"] = m.stateDependentStd
                                   ? json{{"min", m.logStdMin}, {"max", m.logStdMax}}
                                   : json(add("log_std", m.logStd));
    }
    json h = {{"ltlens_env", m_info.env},
              {"obs_dim", m_info.obsDim},
              {"action_kind", toString(m_info.actionKind)},
              {"action_dim", m_info.actionDim},
              {"squash", m_info.squash},
              {"spec", m_info.spec.value_or("")},
              {"model", model},
              {"tensors", tensors}};
    if (!m_info.learner.empty())
        h["learner"] = m_info.learner;
    if (!m_info.features.empty())
        h["features"] = m_info.features;
    const std::string header = h.dump();
    return std::string(kMagic) + std::to_string(header.size()) + "\n" + header + data;
}

void WeightsPolicy::write(const std::filesystem::path& file) const
{
    const std::string bytes = serialise();
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    if (!out)
        fail(file.string(),
             std::string("cannot write the policy file (") + std::strerror(errno) + ")");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out)
        fail(file.string(),
             std::string("cannot write the policy file (") + std::strerror(errno) + ")");
}

} // namespace ltlens::policy
