// Loading, validating, evaluating and saving TorchScript policies. Kept free of C++20 so that
// the fuzz build (clang 14, whose C++20 mode cannot compile LibTorch 1.13) compiles it as C++17.
#include "forward_budget.h"
#include "pickle_guard.h"
#include "policy_file.h"
#include "policy_impl.h"
#include "script_check.h"
#include "script_guard.h"
#include "util/errors.h"
#include "util/input_file.h"
#include "util/sha256.h"
#include "weights_policy.h"

#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include <ATen/Parallel.h>
#include <caffe2/serialize/inline_container.h>
#include <torch/script.h>

namespace ltlens::policy {

std::string toString(ActionKind kind)
{
    return kind == ActionKind::Gaussian ? "gaussian" : "discrete";
}

UntrustedCodeError::UntrustedCodeError(const std::string& file, const std::string& problem)
    : InputError(file + ": " + problem +
                 "; run its code only if you trust the file's author (--trust-policy-code)")
    , m_file(file)
    , m_problem(problem)
{}

namespace {

std::mutex gTrustMutex;
bool gTrustAll = false;
std::set<std::string>& trustedContents()
{
    static std::set<std::string> hashes;
    return hashes;
}

// Policy files are read whole and checked before LibTorch sees their bytes; what is loaded is
// what was checked.
constexpr std::uintmax_t kMaxPolicyBytes = std::uintmax_t{1} << 30;

std::string readPolicyBytes(const std::filesystem::path& path)
{
    return readInputFile(path, "policy", kMaxPolicyBytes);
}

bool isTrusted(const std::string& bytes)
{
    const std::lock_guard<std::mutex> lock(gTrustMutex);
    return gTrustAll || trustedContents().count(sha256Hex(bytes)) > 0;
}

} // namespace

void trustAllPolicyCode(bool trust)
{
    const std::lock_guard<std::mutex> lock(gTrustMutex);
    gTrustAll = trust;
}

void trustPolicyCodeOf(const std::filesystem::path& file)
{
    const std::string hash = sha256Hex(readPolicyBytes(file));
    const std::lock_guard<std::mutex> lock(gTrustMutex);
    trustedContents().insert(hash);
}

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

namespace {

// LibTorch's messages span several lines (a source excerpt, a traceback) and may start with a
// newline; the first line with text says what is wrong.
std::string firstLine(const std::string& what)
{
    std::size_t begin = what.find_first_not_of(" \n\r\t");
    if (begin == std::string::npos)
        return "no message";
    std::string line = what.substr(begin, what.find('\n', begin) - begin);
    while (!line.empty() && (line.back() == ':' || line.back() == ' ' || line.back() == '\r'))
        line.pop_back();
    return line;
}

// The archive's records, checked before LibTorch reads them: the pickles' lengths (see
// pickle_guard.h) and the code's size, nesting and load-time hooks (script_guard.h).
void checkArchive(caffe2::serialize::PyTorchStreamReader& archive, const std::string& file,
                  bool trusted)
{
    const ScriptSourceLimits limits;
    std::size_t codeBytes = 0;
    for (const std::string& name : archive.getAllRecords()) {
        const bool pickle = name.size() >= 3 && name.compare(name.size() - 3, 3, "pkl") == 0;
        const bool code = name.size() >= 3 && name.compare(name.size() - 3, 3, ".py") == 0;
        if (!pickle && !code)
            continue;
        const auto [data, size] = archive.getRecord(name);
        const std::string_view bytes(static_cast<const char*>(data.get()), size);
        if (pickle) {
            if (const auto problem = pickleLengthProblem(bytes))
                fail(file, "not a TorchScript policy file (damaged archive: " + name + ": " +
                               *problem + ")");
            continue;
        }
        codeBytes += size;
        if (codeBytes > limits.maxTotalBytes)
            fail(file, "its TorchScript code is larger than " +
                           std::to_string(limits.maxTotalBytes >> 20) + " MB");
        if (auto problem = scriptSourceProblem(name, bytes, limits)) {
            if (problem->find("__setstate__") != std::string::npos) {
                if (!trusted)
                    throw UntrustedCodeError(file, *problem);
                continue;
            }
            fail(file, "its TorchScript code is refused before compiling (" + *problem + ")");
        }
    }
}

torch::jit::Module loadModule(const std::string& bytes, const std::string& file, bool trusted)
{
    try {
        {
            std::istringstream in(bytes);
            caffe2::serialize::PyTorchStreamReader archive(&in);
            checkArchive(archive, file, trusted);
        }
        std::istringstream in(bytes);
        return torch::jit::load(in);
    } catch (const c10::Error& e) {
        fail(file, "not a TorchScript policy file (" + firstLine(e.what_without_backtrace()) + ")");
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        // LibTorch's unpickler lets std::out_of_range and others escape on damaged archives
        // (found by tests/fuzz/fuzz_policy), and its compiler throws ErrorReport, whose message
        // spans several lines, on code that does not compile.
        fail(file, std::string("not a TorchScript policy file (") + firstLine(e.what()) + ")");
    }
}

// Bounds of the first call on a file's code: a forward that loops, allocates without bound or
// runs long is refused before any real work depends on it.
constexpr std::size_t kProbeBytes = std::size_t{256} << 20;
constexpr double kProbeSeconds = 10.0;
constexpr Eigen::Index kProbeRows = 8;
// Every later forward of untrusted code: far above a policy's needs on a chunk of observations.
constexpr std::size_t kForwardBytes = std::size_t{2} << 30;
// Set while the first call on a file's code runs (TorchScriptPolicy::probe), and when a limit
// stopped it.
thread_local bool tProbing = false;
thread_local bool tProbeStopped = false;

} // namespace

TorchScriptPolicy TorchScriptPolicy::load(const std::filesystem::path& path)
{
    const std::string file = path.string();
    const std::string bytes = readPolicyBytes(path);
    if (WeightsPolicy::hasMagic(bytes)) {
        TorchScriptPolicy p;
        p.m_impl->weights = WeightsPolicy::parse(bytes, file);
        p.m_impl->info = p.m_impl->weights->info();
        return p;
    }
    // One intra-op thread per job: parallelism comes from jobs side by side.
    at::set_num_threads(1);
    const bool trusted = isTrusted(bytes);
    TorchScriptPolicy p = fromModule(loadModule(bytes, file, trusted), file);
    if (trusted)
        return p;
    if (const auto problem = forbiddenOperation(p.m_impl->module))
        throw UntrustedCodeError(file, *problem);
    p.m_impl->trusted = false;
    p.probe();
    return p;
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

bool TorchScriptPolicy::isWeightsOnly() const
{
    return m_impl->weights.has_value();
}

std::optional<int> TorchScriptPolicy::modelAttribute(const std::string& name) const
{
    if (m_impl->weights) {
        const auto* model = m_impl->weights->model();
        return model ? model->attribute(name) : std::nullopt;
    }
    const auto& m = m_impl->module;
    if (!m.hasattr(name) || !m.attr(name).isInt())
        return std::nullopt;
    const auto v = m.attr(name).toInt();
    if (v < 0 || v > (1 << 30))
        return std::nullopt;
    return static_cast<int>(v);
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

c10::IValue runForward(torch::jit::Module& module, const PolicyInfo& info, bool trusted,
                       const torch::Tensor& input)
{
    const std::string& file = info.file;
    std::optional<ForwardBudget> budget;
    if (!trusted)
        budget.emplace(tProbing ? kProbeBytes : kForwardBytes, tProbing ? kProbeSeconds : 0.0);
    try {
        return module.forward({input});
    } catch (const std::exception& e) {
        if (budget && !budget->reason().empty()) {
            tProbeStopped = tProbing;
            fail(file, std::string("the policy's forward was stopped") +
                           (tProbing ? " on its first call (" + std::to_string(kProbeRows) +
                                           " observations)"
                                     : "") +
                           ": " + budget->reason());
        }
        // Errors raised while the interpreter runs (torch::jit::JITException) carry a
        // TorchScript traceback; the last line is the error itself.
        std::string what = e.what();
        if (const auto* c10error = dynamic_cast<const c10::Error*>(&e))
            what = firstLine(c10error->what_without_backtrace());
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

Eigen::MatrixXd weightsLogProbabilities(const WeightsPolicy& policy, const ObservationBatch& obs)
{
    Eigen::MatrixXd logits = policy.logits(obs);
    Eigen::Index nanRows = 0;
    for (Eigen::Index r = 0; r < logits.rows(); ++r) {
        const double top = logits.row(r).maxCoeff();
        const double logSum = std::log((logits.row(r).array() - top).exp().sum()) + top;
        logits.row(r).array() -= logSum;
        nanRows += logits.row(r).hasNaN() ? 1 : 0;
    }
    if (nanRows > 0)
        fail(policy.info().file, "the policy returned NaN for " + std::to_string(nanRows) + " of " +
                                     std::to_string(obs.rows()) + " observations");
    return logits;
}

GaussianBatch weightsGaussian(const WeightsPolicy& policy, const ObservationBatch& obs)
{
    GaussianBatch g = policy.gaussian(obs);
    if (g.mean.hasNaN() || g.logStd.hasNaN())
        fail(policy.info().file,
             "the policy returned NaN for some of " + std::to_string(obs.rows()) + " observations");
    return g;
}

void requireColumns(const PolicyInfo& info, const ObservationBatch& obs)
{
    if (obs.cols() != info.obsDim)
        fail(info.file, "observations have " + std::to_string(obs.cols()) +
                            " columns, the policy expects " + std::to_string(info.obsDim));
}

} // namespace

// Only the limits are checked here. What the forward returns, and any error it raises on zeros,
// come again where the policy is used, with messages that say what the experiment expected.
void TorchScriptPolicy::probe() const
{
    tProbing = true;
    tProbeStopped = false;
    struct Reset {
        ~Reset() { tProbing = false; }
    } reset;
    torch::InferenceMode inference;
    const auto zeros = torch::zeros({kProbeRows, m_impl->info.obsDim}, torch::kFloat32);
    try {
        runForward(m_impl->module, m_impl->info, m_impl->trusted, zeros);
    } catch (const InputError&) {
        if (tProbeStopped)
            throw;
    }
}

Eigen::MatrixXd TorchScriptPolicy::logProbabilities(const ObservationBatch& obs) const
{
    const auto& info = m_impl->info;
    if (info.actionKind != ActionKind::Discrete)
        fail(info.file, "log-probabilities need a discrete policy");
    requireColumns(info, obs);
    if (m_impl->weights)
        return weightsLogProbabilities(*m_impl->weights, obs);
    torch::InferenceMode inference;
    const Eigen::Index rows = obs.rows();
    Eigen::MatrixXd out(rows, info.actionDim);
    Eigen::Index nanRows = 0;
    for (Eigen::Index first = 0; first < rows; first += kChunk) {
        const Eigen::Index n = std::min(kChunk, rows - first);
        auto input = torch::from_blob(const_cast<float*>(obs.data() + first * obs.cols()),
                                      {n, obs.cols()}, torch::kFloat32);
        const auto result = runForward(m_impl->module, info, m_impl->trusted, input);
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
    if (m_impl->weights)
        return weightsGaussian(*m_impl->weights, obs);
    GaussianBatch out{Eigen::MatrixXd(rows, info.actionDim), Eigen::MatrixXd(rows, info.actionDim)};
    Eigen::Index nanRows = 0;
    for (Eigen::Index first = 0; first < rows; first += kChunk) {
        const Eigen::Index n = std::min(kChunk, rows - first);
        auto input = torch::from_blob(const_cast<float*>(obs.data() + first * obs.cols()),
                                      {n, obs.cols()}, torch::kFloat32);
        const auto result = runForward(m_impl->module, info, m_impl->trusted, input);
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
