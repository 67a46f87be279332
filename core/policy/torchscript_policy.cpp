// Loading, validating, evaluating and saving TorchScript policies. Kept free of C++20 so that
// the fuzz build (clang 14, whose C++20 mode cannot compile LibTorch 1.13) compiles it as C++17.
#include "pickle_guard.h"
#include "policy_file.h"
#include "util/errors.h"

#include <fstream>

#include <ATen/Parallel.h>
#include <caffe2/serialize/inline_container.h>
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
        // The pickles are checked before LibTorch reads them (see pickle_guard.h).
        caffe2::serialize::PyTorchStreamReader archive(file);
        for (const std::string& name : archive.getAllRecords()) {
            if (name.size() < 4 || name.compare(name.size() - 4, 4, ".pkl") != 0)
                continue;
            const auto [data, size] = archive.getRecord(name);
            const auto problem =
                pickleLengthProblem(std::string_view(static_cast<const char*>(data.get()), size));
            if (problem)
                fail(file, "not a TorchScript policy file (damaged archive: " + name + ": " +
                               *problem + ")");
        }
        module = torch::jit::load(file);
    } catch (const c10::Error& e) {
        std::string what = e.what_without_backtrace();
        if (auto nl = what.find('\n'); nl != std::string::npos)
            what = what.substr(0, nl);
        fail(file, "not a TorchScript policy file (" + what + ")");
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        // LibTorch's unpickler lets std::out_of_range and others escape on damaged archives
        // (found by tests/fuzz/fuzz_policy).
        fail(file,
             std::string("not a TorchScript policy file (damaged archive: ") + e.what() + ")");
    }
    return fromModule(module, file);
}

void TorchScriptPolicy::save(const std::filesystem::path& file, const std::string& spec) const
{
    auto copy = m_impl->module.clone();
    // A module that was written without a spec (a user's file) gets the attribute; setattr alone
    // throws for a missing one (found by tst_policy_file::unwritableFile).
    if (copy.hasattr("spec") && copy.attr("spec").isString())
        copy.setattr("spec", spec);
    else if (!copy.hasattr("spec"))
        copy.register_attribute("spec", c10::StringType::get(), spec);
    else
        fail(file.string(), "the policy's spec attribute is not a string");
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
        // Bounded before the narrowing, so that 2^32 + 5 is not read as 5 and a huge value does
        // not size the output buffers (found by tests/fuzz/fuzz_policy).
        constexpr std::int64_t kMaxObsDim = 1 << 20;
        constexpr std::int64_t kMaxActionDim = 1 << 16;
        if (obs.toInt() <= 0 || obs.toInt() > kMaxObsDim)
            fail(file, "obs_dim is " + std::to_string(obs.toInt()) + "; expected 1 to " +
                           std::to_string(kMaxObsDim));
        if (dim.toInt() <= 0 || dim.toInt() > kMaxActionDim)
            fail(file, "action_dim is " + std::to_string(dim.toInt()) + "; expected 1 to " +
                           std::to_string(kMaxActionDim));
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
        if (m.hasattr("ltlens_features") && m.attr("ltlens_features").isString())
            info.features = m.attr("ltlens_features").toStringRef();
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

} // namespace ltlens::policy
