// PPO (clipped objective, GAE, value head, entropy bonus) on one CPU thread. Includes torch.
#include "gae.h"
#include "learner.h"
#include "policy/policy_file.h"
#include "session_learner.h"
#include "torch_nets.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <numeric>
#include <optional>

namespace ltlens::learn {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t)
{
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// Running mean and variance of observations (parallel Welford), as SB3's VecNormalize.
struct RunningNorm {
    std::vector<double> mean, var;
    double count = 1e-4;
    explicit RunningNorm(int d)
        : mean(static_cast<size_t>(d), 0.0)
        , var(static_cast<size_t>(d), 1.0)
    {}
    void update(const float* batch, int rows, int d)
    {
        for (int j = 0; j < d; ++j) {
            double m = 0.0;
            for (int i = 0; i < rows; ++i)
                m += batch[static_cast<size_t>(i * d + j)];
            m /= rows;
            double v = 0.0;
            for (int i = 0; i < rows; ++i) {
                const double x = batch[static_cast<size_t>(i * d + j)] - m;
                v += x * x;
            }
            v /= rows;
            const auto J = static_cast<size_t>(j);
            const double delta = m - mean[J];
            const double total = count + rows;
            mean[J] += delta * rows / total;
            var[J] = (var[J] * count + v * rows + delta * delta * count * rows / total) / total;
        }
        count += rows;
    }
    torch::Tensor meanTensor() const { return toTensor(mean, false); }
    torch::Tensor stdTensor() const { return toTensor(var, true); }
    static torch::Tensor toTensor(const std::vector<double>& v, bool sqrtOf)
    {
        auto t = torch::empty({static_cast<int64_t>(v.size())}, torch::kFloat32);
        float* p = t.data_ptr<float>(); // element writes through operator[] are a torch op each
        for (size_t i = 0; i < v.size(); ++i)
            p[i] = static_cast<float>(sqrtOf ? std::sqrt(v[i] + 1e-8) : v[i]);
        return t;
    }
};

// One PPO training, continued rollout by rollout: the state a training keeps between its
// rollouts (networks, optimiser, environments, random streams, observation statistics) lives
// here, so that training to N steps in one call or in several gives the same policy.
class PpoSession final : public TrainingSession {
public:
    PpoSession(const PpoConfig& config, double gamma, const RlTask& task, std::uint64_t seed,
               std::stop_token stop);
    void trainTo(std::int64_t steps, std::stop_token stop,
                 const ProgressCallback& progress) override;
    std::int64_t stepsDone() const override { return m_stepsDone; }
    TrainedPolicy policy() const override;

private:
    std::pair<torch::Tensor, torch::Tensor> heads(const torch::Tensor& x);
    torch::Tensor logProbOf(const torch::Tensor& a, const torch::Tensor& b,
                            const torch::Tensor& act) const;
    torch::Tensor input(const float* raw, int rows) const;
    torch::Tensor normalise(const torch::Tensor& t) const;
    torch::Tensor normalised(const float* raw, int rows) const
    {
        return normalise(input(raw, rows));
    }
    void collectRollout(std::stop_token stop);
    TrainProgress update(std::stop_token stop);

    const PpoConfig m_c;
    const double m_gamma;
    const RlTask& m_task;
    const Clock::time_point m_started;
    std::mt19937_64 m_rng;
    bool m_discrete;
    int m_obsDim;
    std::optional<nets::FeatureMap> m_featureMap;
    std::optional<InputFeatures> m_features;
    int m_D, m_A, m_E, m_T, m_N, m_actCols;
    nets::Mlp m_actor, m_critic;
    torch::Tensor m_logStdParam;
    std::vector<torch::Tensor> m_params;
    std::unique_ptr<torch::optim::Adam> m_optimizer;
    std::vector<std::unique_ptr<RlEnv>> m_envs;
    std::vector<std::mt19937_64> m_envRng;
    RunningNorm m_norm;
    std::vector<float> m_rawObs, m_obsBuf, m_actBuf, m_logpBuf, m_valBuf, m_rewBuf, m_advBuf,
        m_retBuf, m_lastObs, m_envAction;
    std::vector<std::uint8_t> m_doneBuf;
    std::vector<double> m_episodeReturn;
    std::vector<int> m_episodeLength;
    std::deque<std::pair<double, int>> m_recent;
    int m_episodes = 0;
    std::vector<int64_t> m_order;
    std::int64_t m_stepsDone = 0;
    TrainStats m_stats;
};

PpoSession::PpoSession(const PpoConfig& config, double gamma, const RlTask& task,
                       std::uint64_t seed, std::stop_token stop)
    : m_c(config)
    , m_gamma(gamma)
    , m_task(task)
    , m_started(Clock::now())
    , m_rng(seed)
    , m_norm(1)
{
    at::set_num_threads(1);
    const ActionSpace space = task.actionSpace();
    m_discrete = space.discrete();
    m_obsDim = task.obsDim();
    if (m_c.features != "observation") {
        m_features = task.inputFeatures(m_c.features);
        if (!m_features)
            throw InputError("learner.ppo.features: '" + m_c.features +
                             "' is not defined for the environment '" + task.envName() + "'");
        m_featureMap.emplace(m_features->body);
    }
    m_D = m_features ? m_features->dim : m_obsDim; // the networks' input size
    m_A = space.size;
    m_E = m_c.envs;
    m_T = m_c.rolloutSteps;
    m_N = m_E * m_T;
    const bool relu = m_c.activation == "relu";

    std::vector<int> actorSizes{m_D};
    actorSizes.insert(actorSizes.end(), m_c.hidden.begin(), m_c.hidden.end());
    actorSizes.push_back(m_discrete ? m_A : (m_c.stateDependentStd ? 2 * m_A : m_A));
    std::vector<int> criticSizes{m_D};
    criticSizes.insert(criticSizes.end(), m_c.hidden.begin(), m_c.hidden.end());
    criticSizes.push_back(1);
    m_actor = nets::Mlp::create(actorSizes, relu, 0.01, m_rng, stop);
    m_critic = nets::Mlp::create(criticSizes, relu, 1.0, m_rng, stop);
    m_params = m_actor.parameters();
    for (auto& p : m_critic.parameters())
        m_params.push_back(p);
    if (!m_discrete && !m_c.stateDependentStd) {
        m_logStdParam = torch::full({m_A}, m_c.logStdInit, torch::kFloat32).requires_grad_(true);
        m_params.push_back(m_logStdParam);
    }
    m_optimizer = std::make_unique<torch::optim::Adam>(
        m_params, torch::optim::AdamOptions(m_c.learningRate).eps(1e-5));

    for (int e = 0; e < m_E; ++e) {
        m_envs.push_back(task.makeEnv());
        m_envRng.emplace_back(m_rng());
    }
    m_norm = RunningNorm(m_D);
    m_actCols = m_discrete ? 1 : m_A;
    const auto n = static_cast<size_t>(m_N);
    m_rawObs.resize(static_cast<size_t>(m_E * m_obsDim));
    m_obsBuf.resize(n * static_cast<size_t>(m_D));
    m_actBuf.resize(n * static_cast<size_t>(m_actCols));
    m_logpBuf.resize(n);
    m_valBuf.resize(n);
    m_rewBuf.resize(n);
    m_advBuf.resize(n);
    m_retBuf.resize(n);
    m_lastObs.resize(static_cast<size_t>(m_obsDim));
    m_envAction.resize(static_cast<size_t>(m_A));
    m_doneBuf.resize(n);
    for (int e = 0; e < m_E; ++e)
        m_envs[static_cast<size_t>(e)]->reset(
            m_envRng[static_cast<size_t>(e)],
            std::span<float>(m_rawObs.data() + e * m_obsDim, static_cast<size_t>(m_obsDim)));
    m_episodeReturn.assign(static_cast<size_t>(m_E), 0.0);
    m_episodeLength.assign(static_cast<size_t>(m_E), 0);
    m_order.resize(n);
    std::iota(m_order.begin(), m_order.end(), 0);
}

// Actor head: logits, or (mean, log-std) of the pre-clip Gaussian.
std::pair<torch::Tensor, torch::Tensor> PpoSession::heads(const torch::Tensor& x)
{
    auto out = m_actor.forward(x);
    if (m_discrete)
        return {out, {}};
    if (m_c.stateDependentStd)
        return {out.narrow(1, 0, m_A), torch::clamp(out.narrow(1, m_A, m_A), -20.0, 2.0)};
    return {out, m_logStdParam.expand({out.size(0), m_A})};
}

torch::Tensor PpoSession::logProbOf(const torch::Tensor& a, const torch::Tensor& b,
                                    const torch::Tensor& act) const
{
    if (m_discrete)
        return torch::log_softmax(a, 1).gather(1, act.to(torch::kLong)).squeeze(1);
    return nets::gaussianLogProb(a, b, act);
}

// The networks' input before normalisation: the observation, or its features.
torch::Tensor PpoSession::input(const float* raw, int rows) const
{
    auto t = torch::from_blob(const_cast<float*>(raw), {rows, m_obsDim}, torch::kFloat32);
    return m_featureMap ? (*m_featureMap)(t).contiguous() : t.clone();
}

torch::Tensor PpoSession::normalise(const torch::Tensor& t) const
{
    if (!m_c.normalizeObservations)
        return t;
    return torch::clamp((t - m_norm.meanTensor()) / m_norm.stdTensor(), -10.0, 10.0);
}

// One rollout: one batched forward per step for all environments.
void PpoSession::collectRollout(std::stop_token stop)
{
    const int E = m_E, A = m_A, D = m_D, actCols = m_actCols, obsDim = m_obsDim;
    for (int t = 0; t < m_T; ++t) {
        // Every step: a rollout of many environments or long ones takes seconds.
        if (stop.stop_requested())
            throw Cancelled();
        auto f0 = Clock::now();
        torch::Tensor x, sampled, logp, value;
        {
            torch::NoGradGuard noGrad;
            const auto in = input(m_rawObs.data(), E);
            if (m_c.normalizeObservations)
                m_norm.update(in.data_ptr<float>(), E, D);
            x = normalise(in);
            auto [a, b] = heads(x);
            value = m_critic.forward(x).squeeze(1);
            if (m_discrete) {
                const auto probs = torch::softmax(a.to(torch::kFloat64), 1).contiguous();
                const double* p = probs.data_ptr<double>();
                sampled = torch::empty({E, 1}, torch::kFloat32);
                std::uniform_real_distribution<double> uniform(0.0, 1.0);
                for (int e = 0; e < E; ++e) {
                    double u = uniform(m_rng), acc = 0.0;
                    int k = 0;
                    for (; k < A - 1; ++k) {
                        acc += p[e * A + k];
                        if (u < acc)
                            break;
                    }
                    sampled[e][0] = static_cast<float>(k);
                }
            } else {
                sampled = a + torch::exp(b) * nets::standardNormal(E, A, m_rng);
            }
            logp = logProbOf(a, b, sampled);
        }
        std::memcpy(m_obsBuf.data() + t * E * D, x.data_ptr<float>(),
                    sizeof(float) * static_cast<size_t>(E * D));
        std::memcpy(m_actBuf.data() + t * E * actCols, sampled.contiguous().data_ptr<float>(),
                    sizeof(float) * static_cast<size_t>(E * actCols));
        std::memcpy(m_logpBuf.data() + t * E, logp.contiguous().data_ptr<float>(),
                    sizeof(float) * static_cast<size_t>(E));
        std::memcpy(m_valBuf.data() + t * E, value.contiguous().data_ptr<float>(),
                    sizeof(float) * static_cast<size_t>(E));
        auto e0 = Clock::now();
        m_stats.forwardSeconds += std::chrono::duration<double>(e0 - f0).count();
        for (int e = 0; e < E; ++e) {
            const float* act = m_actBuf.data() + (t * E + e) * actCols;
            for (int j = 0; j < actCols; ++j)
                m_envAction[static_cast<size_t>(j)] =
                    m_discrete ? act[j] : std::clamp(act[j], -1.0f, 1.0f);
            auto* env = m_envs[static_cast<size_t>(e)].get();
            std::span<float> obs(m_rawObs.data() + e * obsDim, static_cast<size_t>(obsDim));
            const auto step =
                env->step(std::span<const float>(m_envAction.data(), static_cast<size_t>(actCols)),
                          m_envRng[static_cast<size_t>(e)], obs);
            const size_t k = static_cast<size_t>(t * E + e);
            m_rewBuf[k] = static_cast<float>(step.reward);
            m_doneBuf[k] = (step.terminated || step.truncated) ? 1 : 0;
            m_episodeReturn[static_cast<size_t>(e)] += step.reward;
            m_episodeLength[static_cast<size_t>(e)] += 1;
            if (step.truncated) {
                // Time limits are not part of the task: bootstrap from the last observation.
                torch::NoGradGuard noGrad;
                std::copy(obs.begin(), obs.end(), m_lastObs.begin());
                const auto v = m_critic.forward(normalised(m_lastObs.data(), 1)).item<float>();
                m_rewBuf[k] += static_cast<float>(m_gamma * v);
            }
            if (m_doneBuf[k]) {
                m_recent.emplace_back(m_episodeReturn[static_cast<size_t>(e)],
                                      m_episodeLength[static_cast<size_t>(e)]);
                if (m_recent.size() > 100)
                    m_recent.pop_front();
                ++m_episodes;
                m_episodeReturn[static_cast<size_t>(e)] = 0.0;
                m_episodeLength[static_cast<size_t>(e)] = 0;
                env->reset(m_envRng[static_cast<size_t>(e)], obs);
            }
        }
        m_stats.envSeconds += since(e0);
    }
    m_stepsDone += m_N;
}

// The epochs of minibatch updates on the last rollout; its point of the learning curve.
TrainProgress PpoSession::update(std::stop_token stop)
{
    const int E = m_E, T = m_T, N = m_N, D = m_D, actCols = m_actCols;
    const auto u0 = Clock::now();
    std::vector<float> nextValues(static_cast<size_t>(E));
    {
        torch::NoGradGuard noGrad;
        const auto v = m_critic.forward(normalised(m_rawObs.data(), E)).squeeze(1).contiguous();
        std::memcpy(nextValues.data(), v.data_ptr<float>(), sizeof(float) * static_cast<size_t>(E));
    }
    computeGae(T, E, m_rewBuf, m_valBuf, m_doneBuf, nextValues, m_gamma, m_c.gaeLambda, m_advBuf,
               m_retBuf);

    const auto obsT = torch::from_blob(m_obsBuf.data(), {N, D}, torch::kFloat32);
    const auto actT = torch::from_blob(m_actBuf.data(), {N, actCols}, torch::kFloat32);
    const auto logpT = torch::from_blob(m_logpBuf.data(), {N}, torch::kFloat32);
    const auto advT = torch::from_blob(m_advBuf.data(), {N}, torch::kFloat32);
    const auto retT = torch::from_blob(m_retBuf.data(), {N}, torch::kFloat32);
    double pgSum = 0.0, vSum = 0.0, entSum = 0.0, clipSum = 0.0;
    int batches = 0;
    const int mb = std::min(m_c.minibatch, N);
    for (int epoch = 0; epoch < m_c.epochs; ++epoch) {
        std::shuffle(m_order.begin(), m_order.end(), m_rng);
        for (int first = 0; first + mb <= N; first += mb) {
            if (stop.stop_requested())
                throw Cancelled();
            const auto idx = torch::from_blob(m_order.data() + first, {mb}, torch::kInt64);
            const auto x = obsT.index_select(0, idx);
            const auto act = actT.index_select(0, idx);
            auto adv = advT.index_select(0, idx);
            if (m_c.normalizeAdvantages && mb > 1)
                adv = (adv - adv.mean()) / (adv.std() + 1e-8);
            auto [a, b] = heads(x);
            const auto logp = logProbOf(a, b, act);
            const auto ratio = torch::exp(logp - logpT.index_select(0, idx));
            const auto pg =
                -torch::min(ratio * adv, torch::clamp(ratio, 1.0 - m_c.clip, 1.0 + m_c.clip) * adv)
                     .mean();
            const auto v = m_critic.forward(x).squeeze(1);
            const auto vl = torch::mse_loss(v, retT.index_select(0, idx));
            const auto ent =
                m_discrete ? nets::categoricalEntropy(a).mean() : nets::gaussianEntropy(b).mean();
            const auto loss = pg + m_c.valueCoef * vl - m_c.entropyCoef * ent;
            m_optimizer->zero_grad();
            loss.backward();
            torch::nn::utils::clip_grad_norm_(m_params, m_c.maxGradNorm);
            m_optimizer->step();
            pgSum += pg.item<double>();
            vSum += vl.item<double>();
            entSum += ent.item<double>();
            clipSum += ((ratio - 1.0).abs() > m_c.clip).to(torch::kFloat32).mean().item<double>();
            ++batches;
            ++m_stats.updates;
        }
    }
    m_stats.updateSeconds += since(u0);

    TrainProgress point;
    point.steps = m_stepsDone;
    point.totalSteps = m_c.steps;
    point.episodes = m_episodes;
    for (const auto& [ret, len] : m_recent) {
        point.meanEpisodeReturn += ret / static_cast<double>(m_recent.size());
        point.meanEpisodeLength += len / static_cast<double>(m_recent.size());
    }
    if (batches > 0) {
        point.policyLoss = pgSum / batches;
        point.valueLoss = vSum / batches;
        point.entropy = entSum / batches;
        point.extra = clipSum / batches;
    }
    return point;
}

void PpoSession::trainTo(std::int64_t steps, std::stop_token stop, const ProgressCallback& progress)
{
    at::set_num_threads(1);
    while (m_stepsDone < steps) {
        if (stop.stop_requested())
            throw Cancelled();
        collectRollout(stop);
        if (stop.stop_requested())
            throw Cancelled();
        const TrainProgress point = update(stop);
        m_stats.curve.push_back(point);
        if (progress)
            progress(point);
    }
    m_stats.envSteps = m_stepsDone;
}

TrainedPolicy PpoSession::policy() const
{
    nets::ActorExport ex;
    ex.env = m_task.envName();
    ex.obsDim = m_obsDim;
    if (m_features) {
        ex.featuresName = m_features->name;
        ex.featuresBody = m_features->body;
        ex.cellsRows = m_features->cellsRows;
        ex.cellsCols = m_features->cellsCols;
    }
    ex.discrete = m_discrete;
    ex.actionDim = m_A;
    ex.squash = false;
    ex.learner = "ppo";
    ex.actor = m_actor.clone();
    ex.stateDependentStd = m_c.stateDependentStd;
    if (m_logStdParam.defined())
        ex.logStd = m_logStdParam.detach().clone();
    if (m_c.normalizeObservations) {
        ex.obsMean = m_norm.meanTensor();
        ex.obsStd = m_norm.stdTensor();
        ex.obsClip = 10.0;
    }
    TrainedPolicy result;
    result.network = std::make_shared<policy::TorchScriptPolicy>(
        policy::TorchScriptPolicy::fromModule(nets::exportActor(ex), "<trained ppo policy>"));
    result.stats = m_stats;
    result.stats.seconds = since(m_started);
    return result;
}

} // namespace

std::unique_ptr<Learner> makePpoLearner(const PpoConfig& config, double gamma)
{
    if (config.envs < 1 || config.rolloutSteps < 1 || config.minibatch < 1 || config.epochs < 1 ||
        config.steps < 1 || config.hidden.empty())
        throw InputError("learner.ppo: steps, envs, rollout_steps, minibatch, epochs and "
                         "hidden must be positive");
    return std::make_unique<SessionLearner<PpoConfig, PpoSession>>("ppo", config, gamma);
}

} // namespace ltlens::learn
