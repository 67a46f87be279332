#include "torch_nets.h"

#include "util/errors.h"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

namespace ltlens::learn::nets {

namespace {

torch::Tensor orthogonal(int in, int out, double gain, std::mt19937_64& rng)
{
    const int m = std::max(in, out);
    const int n = std::min(in, out);
    std::normal_distribution<double> normal(0.0, 1.0);
    Eigen::MatrixXd a(m, n);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < m; ++i)
            a(i, j) = normal(rng);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(m, n);
    const Eigen::MatrixXd r = qr.matrixQR().topLeftCorner(n, n);
    for (int j = 0; j < n; ++j)
        if (r(j, j) < 0.0)
            q.col(j) *= -1.0;
    auto w = torch::empty({in, out}, torch::kFloat32);
    auto acc = w.accessor<float, 2>();
    for (int i = 0; i < in; ++i)
        for (int o = 0; o < out; ++o)
            acc[i][o] = static_cast<float>(gain * (in >= out ? q(i, o) : q(o, i)));
    return w;
}

} // namespace

Mlp Mlp::create(const std::vector<int>& sizes, bool relu, double outputGain, std::mt19937_64& rng,
                std::stop_token stop)
{
    Mlp net;
    net.relu = relu;
    for (size_t k = 0; k + 1 < sizes.size(); ++k) {
        if (stop.stop_requested())
            throw Cancelled();
        const bool last = k + 2 == sizes.size();
        const double gain = last ? outputGain : std::sqrt(2.0);
        net.weights.push_back(orthogonal(sizes[k], sizes[k + 1], gain, rng).requires_grad_(true));
        net.biases.push_back(torch::zeros({sizes[k + 1]}, torch::kFloat32).requires_grad_(true));
    }
    return net;
}

torch::Tensor Mlp::forward(const torch::Tensor& input) const
{
    torch::Tensor x = input;
    for (size_t k = 0; k < weights.size(); ++k) {
        x = torch::addmm(biases[k], x, weights[k]);
        if (k + 1 < weights.size())
            x = relu ? torch::relu(x) : torch::tanh(x);
    }
    return x;
}

std::vector<torch::Tensor> Mlp::parameters() const
{
    std::vector<torch::Tensor> p;
    for (size_t k = 0; k < weights.size(); ++k) {
        p.push_back(weights[k]);
        p.push_back(biases[k]);
    }
    return p;
}

Mlp Mlp::clone() const
{
    Mlp c;
    c.relu = relu;
    for (size_t k = 0; k < weights.size(); ++k) {
        c.weights.push_back(weights[k].detach().clone());
        c.biases.push_back(biases[k].detach().clone());
    }
    return c;
}

void polyakUpdate(Mlp& target, const Mlp& source, double tau)
{
    torch::NoGradGuard noGrad;
    for (size_t k = 0; k < target.weights.size(); ++k) {
        target.weights[k].mul_(1.0 - tau).add_(source.weights[k], tau);
        target.biases[k].mul_(1.0 - tau).add_(source.biases[k], tau);
    }
}

torch::Tensor standardNormal(std::int64_t rows, std::int64_t cols, std::mt19937_64& rng)
{
    std::normal_distribution<float> normal(0.0f, 1.0f);
    auto t = torch::empty({rows, cols}, torch::kFloat32);
    float* p = t.data_ptr<float>();
    for (std::int64_t i = 0; i < rows * cols; ++i)
        p[i] = normal(rng);
    return t;
}

torch::Tensor gaussianLogProb(const torch::Tensor& mean, const torch::Tensor& logStd,
                              const torch::Tensor& x)
{
    static const double kHalfLog2Pi = 0.5 * std::log(2.0 * M_PI);
    const auto z = (x - mean) * torch::exp(-logStd);
    return (-0.5 * z * z - logStd - kHalfLog2Pi).sum(-1);
}

torch::Tensor gaussianEntropy(const torch::Tensor& logStd)
{
    static const double kHalfLog2PiE = 0.5 * std::log(2.0 * M_PI * M_E);
    return (logStd + kHalfLog2PiE).sum(-1);
}

torch::Tensor squashedGaussianLogProb(const torch::Tensor& mean, const torch::Tensor& logStd,
                                      const torch::Tensor& u)
{
    // log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)), stable for large |u|.
    const auto logDet = 2.0 * (std::log(2.0) - u - torch::softplus(-2.0 * u));
    return gaussianLogProb(mean, logStd, u) - logDet.sum(-1);
}

torch::Tensor categoricalEntropy(const torch::Tensor& logits)
{
    const auto lp = torch::log_softmax(logits, -1);
    return -(lp.exp() * lp).sum(-1);
}

torch::jit::Module exportActor(const ActorExport& a)
{
    using namespace torch::jit;
    Module m(a.discrete ? "LtlensDiscreteActor" : "LtlensGaussianActor");
    torch::NoGradGuard noGrad;
    const int layers = static_cast<int>(a.actor.weights.size());
    for (int k = 0; k < layers; ++k) {
        const auto K = static_cast<size_t>(k);
        const std::string index = std::to_string(k);
        m.register_buffer(std::string("w").append(index),
                          a.actor.weights[K].detach().clone().contiguous());
        m.register_buffer(std::string("b").append(index),
                          a.actor.biases[K].detach().clone().contiguous());
    }
    const int inputs = a.actor.inputs();
    const auto obsMean = a.obsMean.defined() ? a.obsMean : torch::zeros({inputs});
    const auto obsStd = a.obsStd.defined() ? a.obsStd : torch::ones({inputs});
    m.register_buffer("obs_mean", obsMean.detach().clone().to(torch::kFloat32));
    m.register_buffer("obs_std", obsStd.detach().clone().to(torch::kFloat32));
    if (!a.discrete && !a.stateDependentStd)
        m.register_buffer("log_std", a.logStd.detach().clone().to(torch::kFloat32));
    m.register_attribute("ltlens_env", c10::StringType::get(), a.env);
    m.register_attribute("obs_dim", c10::IntType::get(), static_cast<int64_t>(a.obsDim));
    m.register_attribute("action_kind", c10::StringType::get(),
                         std::string(a.discrete ? "discrete" : "gaussian"));
    m.register_attribute("action_dim", c10::IntType::get(), static_cast<int64_t>(a.actionDim));
    m.register_attribute("squash", c10::BoolType::get(), a.squash);
    m.register_attribute("spec", c10::StringType::get(), a.spec);
    m.register_attribute("ltlens_learner", c10::StringType::get(), a.learner);
    // How forward computes, so that the actor can be written in the weights-only format.
    m.register_attribute("ltlens_activation", c10::StringType::get(),
                         std::string(a.actor.relu ? "relu" : "tanh"));
    m.register_attribute("ltlens_obs_clip", c10::FloatType::get(), a.obsClip);
    m.register_attribute("ltlens_log_std_min", c10::FloatType::get(), a.logStdMin);
    m.register_attribute("ltlens_log_std_max", c10::FloatType::get(), a.logStdMax);
    if (a.cellsRows > 0) {
        m.register_attribute("ltlens_cells_rows", c10::IntType::get(),
                             static_cast<int64_t>(a.cellsRows));
        m.register_attribute("ltlens_cells_cols", c10::IntType::get(),
                             static_cast<int64_t>(a.cellsCols));
    }
    const bool features = !a.featuresBody.empty();
    if (features)
        m.register_attribute("ltlens_features", c10::StringType::get(), a.featuresName);

    std::ostringstream src;
    src.precision(17);
    if (features)
        src << "def features(self, obs: Tensor) -> Tensor:\n" << a.featuresBody << "\n";
    src << (a.discrete ? "def forward(self, obs: Tensor) -> Tensor:\n"
                       : "def forward(self, obs: Tensor) -> Tuple[Tensor, Tensor]:\n");
    const char* input = features ? "self.features(obs)" : "obs";
    if (a.obsClip > 0.0)
        src << "    x = torch.clamp((" << input << " - self.obs_mean) / self.obs_std, "
            << -a.obsClip << ", " << a.obsClip << ")\n";
    else
        src << "    x = (" << input << " - self.obs_mean) / self.obs_std\n";
    const char* act = a.actor.relu ? "torch.relu" : "torch.tanh";
    for (int k = 0; k + 1 < layers; ++k)
        src << "    x = " << act << "(torch.addmm(self.b" << k << ", x, self.w" << k << "))\n";
    src << "    out = torch.addmm(self.b" << layers - 1 << ", x, self.w" << layers - 1 << ")\n";
    if (a.discrete) {
        src << "    return out\n";
    } else if (a.stateDependentStd) {
        src << "    mean = out[:, :self.action_dim]\n"
            << "    log_std = torch.clamp(out[:, self.action_dim:], " << a.logStdMin << ", "
            << a.logStdMax << ")\n"
            << "    return (mean, log_std)\n";
    } else {
        src << "    return (out, torch.zeros_like(out) + self.log_std)\n";
    }
    m.define(src.str());
    m.eval();
    return m;
}

FeatureMap::FeatureMap(const std::string& body)
    : m_unit(torch::jit::compile("def features(obs: Tensor) -> Tensor:\n" + body))
{}

torch::Tensor FeatureMap::operator()(const torch::Tensor& obs) const
{
    return m_unit->run_method("features", obs).toTensor();
}

} // namespace ltlens::learn::nets

// Eigen front-ends of the distributions above (distributions.h).
#include "distributions.h"

namespace ltlens::learn {

namespace {

torch::Tensor toTensor(const Eigen::MatrixXd& m)
{
    auto t = torch::empty({m.rows(), m.cols()}, torch::kFloat64);
    for (Eigen::Index i = 0; i < m.rows(); ++i)
        for (Eigen::Index j = 0; j < m.cols(); ++j)
            t[i][j] = m(i, j);
    return t;
}

Eigen::VectorXd toVector(const torch::Tensor& t)
{
    const auto c = t.to(torch::kFloat64).contiguous();
    return Eigen::Map<const Eigen::VectorXd>(c.data_ptr<double>(), c.numel());
}

} // namespace

Eigen::VectorXd gaussianLogProb(const Eigen::MatrixXd& mean, const Eigen::MatrixXd& logStd,
                                const Eigen::MatrixXd& x)
{
    return toVector(nets::gaussianLogProb(toTensor(mean), toTensor(logStd), toTensor(x)));
}

Eigen::VectorXd gaussianEntropy(const Eigen::MatrixXd& logStd)
{
    return toVector(nets::gaussianEntropy(toTensor(logStd)));
}

Eigen::VectorXd squashedGaussianLogProb(const Eigen::MatrixXd& mean, const Eigen::MatrixXd& logStd,
                                        const Eigen::MatrixXd& u)
{
    return toVector(nets::squashedGaussianLogProb(toTensor(mean), toTensor(logStd), toTensor(u)));
}

Eigen::VectorXd categoricalEntropy(const Eigen::MatrixXd& logits)
{
    return toVector(nets::categoricalEntropy(toTensor(logits)));
}

Eigen::MatrixXd computeInputFeatures(const InputFeatures& features, const Eigen::MatrixXd& obs)
{
    const auto out =
        nets::FeatureMap(features.body)(toTensor(obs).to(torch::kFloat32)).to(torch::kFloat64);
    Eigen::MatrixXd m(out.size(0), out.size(1));
    const auto a = out.accessor<double, 2>();
    for (Eigen::Index i = 0; i < m.rows(); ++i)
        for (Eigen::Index j = 0; j < m.cols(); ++j)
            m(i, j) = a[i][j];
    return m;
}

} // namespace ltlens::learn
