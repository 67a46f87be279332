// The only translation unit (with core/learn's RL learners) that includes torch.
#include "env/ctf/ctf_model.h"
#include "policy_file.h"
#include "util/errors.h"

#include <fstream>

#include <ATen/Parallel.h>
#include <torch/script.h>

namespace ltlens::policy {

std::string toString(ActionKind kind)
{
    return kind == ActionKind::Gaussian ? "gaussian" : "discrete";
}

struct TorchScriptPolicy::Impl {
    torch::jit::Module module;
    PolicyInfo info;
};

TorchScriptPolicy::TorchScriptPolicy()
    : m_impl(std::make_unique<Impl>())
{}
TorchScriptPolicy::TorchScriptPolicy(TorchScriptPolicy&&) noexcept = default;
TorchScriptPolicy& TorchScriptPolicy::operator=(TorchScriptPolicy&&) noexcept = default;
TorchScriptPolicy::~TorchScriptPolicy() = default;

const PolicyInfo& TorchScriptPolicy::info() const
{
    return m_impl->info;
}

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& message)
{
    throw InputError(file + ": " + message);
}

c10::IValue attribute(const torch::jit::Module& m, const std::string& file, const std::string& name)
{
    if (!m.hasattr(name))
        fail(file, "policy file has no attribute '" + name +
                       "' (required: ltlens_env, obs_dim, action_kind, action_dim, squash; see "
                       "docs/policy-files.md)");
    return m.attr(name);
}

} // namespace

TorchScriptPolicy TorchScriptPolicy::load(const std::filesystem::path& path)
{
    const std::string file = path.string();
    if (!std::ifstream(path).good())
        fail(file, "cannot open the policy file");
    // One intra-op thread per job: parallelism comes from jobs side by side.
    at::set_num_threads(1);
    torch::jit::Module module;
    try {
        module = torch::jit::load(file);
    } catch (const c10::Error& e) {
        std::string what = e.what_without_backtrace();
        if (auto nl = what.find('\n'); nl != std::string::npos)
            what = what.substr(0, nl);
        fail(file, "not a TorchScript policy file (" + what + ")");
    }
    return fromModule(module, file);
}

void TorchScriptPolicy::save(const std::filesystem::path& file, const std::string& spec) const
{
    auto copy = m_impl->module.clone();
    copy.setattr("spec", spec);
    try {
        copy.save(file.string());
    } catch (const c10::Error& e) {
        throw InputError(file.string() + ": cannot write the policy file (" +
                         e.what_without_backtrace() + ")");
    }
}

TorchScriptPolicy TorchScriptPolicy::fromModule(const torch::jit::Module& module,
                                                const std::string& file)
{
    TorchScriptPolicy p;
    p.m_impl->module = module;
    p.m_impl->module.eval();
    auto& info = p.m_impl->info;
    info.file = file;
    const auto& m = p.m_impl->module;
    try {
        const auto env = attribute(m, file, "ltlens_env");
        const auto obs = attribute(m, file, "obs_dim");
        const auto kind = attribute(m, file, "action_kind");
        const auto dim = attribute(m, file, "action_dim");
        const auto squash = attribute(m, file, "squash");
        if (!env.isString() || !kind.isString())
            fail(file, "attributes ltlens_env and action_kind must be strings");
        if (!obs.isInt() || !dim.isInt())
            fail(file, "attributes obs_dim and action_dim must be ints");
        if (!squash.isBool())
            fail(file, "attribute squash must be a bool");
        info.env = env.toStringRef();
        info.obsDim = static_cast<int>(obs.toInt());
        info.actionDim = static_cast<int>(dim.toInt());
        info.squash = squash.toBool();
        const std::string k = kind.toStringRef();
        if (k == "discrete")
            info.actionKind = ActionKind::Discrete;
        else if (k == "gaussian")
            info.actionKind = ActionKind::Gaussian;
        else
            fail(file, "action_kind is '" + k + "'; expected 'discrete' or 'gaussian'");
        if (m.hasattr("spec") && m.attr("spec").isString() && !m.attr("spec").toStringRef().empty())
            info.spec = m.attr("spec").toStringRef();
        if (m.hasattr("ltlens_learner") && m.attr("ltlens_learner").isString())
            info.learner = m.attr("ltlens_learner").toStringRef();
        if (info.obsDim <= 0 || info.actionDim <= 0)
            fail(file, "obs_dim and action_dim must be positive");
    } catch (const c10::Error& e) {
        fail(file, std::string("cannot read the policy's attributes (") +
                       e.what_without_backtrace() + ")");
    }
    if (!m.find_method("forward"))
        fail(file, "policy module has no forward method");
    return p;
}

void TorchScriptPolicy::save(const std::filesystem::path& file) const
{
    try {
        m_impl->module.save(file.string());
    } catch (const c10::Error& e) {
        throw InputError(file.string() + ": cannot write the policy file (" +
                         e.what_without_backtrace() + ")");
    }
}

void TorchScriptPolicy::requireShape(const std::string& env, int obsDim, ActionKind kind,
                                     int actionDim) const
{
    const auto& i = m_impl->info;
    if (i.env != env)
        fail(i.file,
             "policy is for environment '" + i.env + "', the experiment's is '" + env + "'");
    if (i.obsDim != obsDim)
        fail(i.file, "policy expects obs_dim " + std::to_string(i.obsDim) + ", environment '" +
                         env + "' gives observations of size " + std::to_string(obsDim));
    if (i.actionKind != kind)
        fail(i.file, "policy has " + toString(i.actionKind) + " actions, environment '" + env +
                         "' has " + toString(kind) + " actions");
    if (i.actionDim != actionDim)
        fail(i.file, "policy has action_dim " + std::to_string(i.actionDim) + ", environment '" +
                         env + "' has " + std::to_string(actionDim));
}

namespace {

c10::IValue runForward(torch::jit::Module& module, const std::string& file,
                       const torch::Tensor& input)
{
    try {
        return module.forward({input});
    } catch (const c10::Error& e) {
        std::string what = e.what_without_backtrace();
        if (auto nl = what.find('\n'); nl != std::string::npos)
            what = what.substr(0, nl);
        fail(file, "forward failed (" + what + ")");
    } catch (const std::exception& e) {
        // Errors raised while the interpreter runs (torch::jit::JITException) carry a
        // TorchScript traceback; the last line is the error itself.
        std::string what = e.what();
        while (!what.empty() && (what.back() == '\n' || what.back() == ' '))
            what.pop_back();
        if (auto nl = what.rfind('\n'); nl != std::string::npos)
            what = what.substr(nl + 1);
        fail(file, "forward failed (" + what + ")");
    }
}

void requireShape2(const torch::Tensor& t, const std::string& file, const char* what,
                   Eigen::Index rows, int cols)
{
    if (t.dim() != 2 || t.size(0) != rows || t.size(1) != cols)
        fail(file, std::string("forward returned ") + what + " of shape " + c10::str(t.sizes()) +
                       ", expected [" + std::to_string(rows) + ", " + std::to_string(cols) + "]");
}

// Copies a [n, d] tensor into rows first.. of `out`; returns how many rows hold NaN.
Eigen::Index copyRows(const torch::Tensor& t, Eigen::MatrixXd& out, Eigen::Index first)
{
    const auto d = t.to(torch::kFloat64).contiguous();
    const double* data = d.data_ptr<double>();
    const Eigen::Index n = d.size(0), cols = d.size(1);
    Eigen::Index nanRows = 0;
    for (Eigen::Index r = 0; r < n; ++r) {
        bool bad = false;
        for (Eigen::Index a = 0; a < cols; ++a) {
            const double v = data[r * cols + a];
            bad = bad || std::isnan(v);
            out(first + r, a) = v;
        }
        nanRows += bad ? 1 : 0;
    }
    return nanRows;
}

constexpr Eigen::Index kChunk = 4096;

void requireColumns(const PolicyInfo& info, const ObservationBatch& obs)
{
    if (obs.cols() != info.obsDim)
        fail(info.file, "observations have " + std::to_string(obs.cols()) +
                            " columns, the policy expects " + std::to_string(info.obsDim));
}

} // namespace

Eigen::MatrixXd TorchScriptPolicy::logProbabilities(const ObservationBatch& obs) const
{
    const auto& info = m_impl->info;
    if (info.actionKind != ActionKind::Discrete)
        fail(info.file, "log-probabilities need a discrete policy");
    requireColumns(info, obs);
    torch::InferenceMode inference;
    const Eigen::Index rows = obs.rows();
    Eigen::MatrixXd out(rows, info.actionDim);
    Eigen::Index nanRows = 0;
    for (Eigen::Index first = 0; first < rows; first += kChunk) {
        const Eigen::Index n = std::min(kChunk, rows - first);
        auto input = torch::from_blob(const_cast<float*>(obs.data() + first * obs.cols()),
                                      {n, obs.cols()}, torch::kFloat32);
        const auto result = runForward(m_impl->module, info.file, input);
        if (!result.isTensor())
            fail(info.file, "forward must return a tensor of logits for a discrete policy");
        const auto logits = result.toTensor();
        requireShape2(logits, info.file, "logits", n, info.actionDim);
        nanRows += copyRows(torch::log_softmax(logits.to(torch::kFloat64), 1), out, first);
    }
    if (nanRows > 0)
        fail(info.file, "the policy returned NaN for " + std::to_string(nanRows) + " of " +
                            std::to_string(rows) + " observations");
    return out;
}

GaussianBatch TorchScriptPolicy::gaussian(const ObservationBatch& obs) const
{
    const auto& info = m_impl->info;
    if (info.actionKind != ActionKind::Gaussian)
        fail(info.file, "mean and log-std need a Gaussian policy");
    requireColumns(info, obs);
    torch::InferenceMode inference;
    const Eigen::Index rows = obs.rows();
    GaussianBatch out{Eigen::MatrixXd(rows, info.actionDim), Eigen::MatrixXd(rows, info.actionDim)};
    Eigen::Index nanRows = 0;
    for (Eigen::Index first = 0; first < rows; first += kChunk) {
        const Eigen::Index n = std::min(kChunk, rows - first);
        auto input = torch::from_blob(const_cast<float*>(obs.data() + first * obs.cols()),
                                      {n, obs.cols()}, torch::kFloat32);
        const auto result = runForward(m_impl->module, info.file, input);
        if (!result.isTuple() || result.toTupleRef().elements().size() != 2 ||
            !result.toTupleRef().elements()[0].isTensor() ||
            !result.toTupleRef().elements()[1].isTensor())
            fail(info.file, "forward must return a tuple (mean, log_std) for a Gaussian policy");
        const auto mean = result.toTupleRef().elements()[0].toTensor();
        const auto logStd = result.toTupleRef().elements()[1].toTensor();
        requireShape2(mean, info.file, "mean", n, info.actionDim);
        requireShape2(logStd, info.file, "log_std", n, info.actionDim);
        nanRows = std::max(nanRows,
                           copyRows(mean, out.mean, first) + copyRows(logStd, out.logStd, first));
    }
    if (nanRows > 0)
        fail(info.file,
             "the policy returned NaN for some of " + std::to_string(rows) + " observations");
    return out;
}

void saveCtfTablePolicy(const std::filesystem::path& file, const env::ctf::CtfModel& model,
                        const Eigen::MatrixXd& logPolicy, const std::string& spec)
{
    using namespace torch::jit;
    const auto& map = model.map();
    Module m("LtlensCtfTablePolicy");
    auto logits = torch::empty({logPolicy.rows(), logPolicy.cols()}, torch::kFloat32);
    for (Eigen::Index s = 0; s < logPolicy.rows(); ++s)
        for (Eigen::Index a = 0; a < logPolicy.cols(); ++a)
            logits[s][a] = static_cast<float>(std::max(logPolicy(s, a), -80.0));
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
    ObservationBatch obs(model.stateCount(), env::ctf::kObservationSize);
    for (int s = 0; s < model.stateCount(); ++s)
        env::ctf::encodeObservation(
            model, model.state(s), std::span<float>(obs.row(s).data(), env::ctf::kObservationSize));
    return policy.logProbabilities(obs);
}

} // namespace ltlens::policy
