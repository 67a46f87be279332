// PPO (clipped objective, GAE, value head, entropy bonus) on one CPU thread. Includes torch.
#include "gae.h"
#include "learner.h"
#include "policy/policy_file.h"
#include "torch_nets.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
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

class PpoLearner : public Learner {
public:
    PpoLearner(PpoConfig config, double gamma)
        : m_c(std::move(config))
        , m_gamma(gamma)
    {
        if (m_c.envs < 1 || m_c.rolloutSteps < 1 || m_c.minibatch < 1 || m_c.epochs < 1 ||
            m_c.steps < 1 || m_c.hidden.empty())
            throw InputError("learner.ppo: steps, envs, rollout_steps, minibatch, epochs and "
                             "hidden must be positive");
    }
    std::string name() const override { return "ppo"; }
    TrainedPolicy train(const RlTask& task, std::uint64_t seed, std::stop_token stop,
                        const ProgressCallback& progress) const override;

private:
    PpoConfig m_c;
    double m_gamma;
};

TrainedPolicy PpoLearner::train(const RlTask& task, std::uint64_t seed, std::stop_token stop,
                                const ProgressCallback& progress) const
{
    at::set_num_threads(1);
    const auto started = Clock::now();
    std::mt19937_64 rng(seed);
    const ActionSpace space = task.actionSpace();
    const bool discrete = space.discrete();
    const int obsDim = task.obsDim();
    std::optional<nets::FeatureMap> featureMap;
    std::optional<InputFeatures> features;
    if (m_c.features != "observation") {
        features = task.inputFeatures(m_c.features);
        if (!features)
            throw InputError("learner.ppo.features: '" + m_c.features +
                             "' is not defined for the environment '" + task.envName() + "'");
        featureMap.emplace(features->body);
    }
    const int D = features ? features->dim : obsDim; // the networks' input size
    const int A = space.size;
    const int E = m_c.envs;
    const int T = m_c.rolloutSteps;
    const int N = E * T;
    const bool relu = m_c.activation == "relu";

    std::vector<int> actorSizes{D};
    actorSizes.insert(actorSizes.end(), m_c.hidden.begin(), m_c.hidden.end());
    actorSizes.push_back(discrete ? A : (m_c.stateDependentStd ? 2 * A : A));
    std::vector<int> criticSizes{D};
    criticSizes.insert(criticSizes.end(), m_c.hidden.begin(), m_c.hidden.end());
    criticSizes.push_back(1);
    nets::Mlp actor = nets::Mlp::create(actorSizes, relu, 0.01, rng, stop);
    nets::Mlp critic = nets::Mlp::create(criticSizes, relu, 1.0, rng, stop);
    torch::Tensor logStdParam;
    std::vector<torch::Tensor> params = actor.parameters();
    for (auto& p : critic.parameters())
        params.push_back(p);
    if (!discrete && !m_c.stateDependentStd) {
        logStdParam = torch::full({A}, m_c.logStdInit, torch::kFloat32).requires_grad_(true);
        params.push_back(logStdParam);
    }
    torch::optim::Adam optimizer(params, torch::optim::AdamOptions(m_c.learningRate).eps(1e-5));

    // Actor head: logits, or (mean, log-std) of the pre-clip Gaussian.
    auto heads = [&](const torch::Tensor& x) -> std::pair<torch::Tensor, torch::Tensor> {
        auto out = actor.forward(x);
        if (discrete)
            return {out, {}};
        if (m_c.stateDependentStd)
            return {out.narrow(1, 0, A), torch::clamp(out.narrow(1, A, A), -20.0, 2.0)};
        return {out, logStdParam.expand({out.size(0), A})};
    };
    auto logProbOf = [&](const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& act) {
        if (discrete)
            return torch::log_softmax(a, 1).gather(1, act.to(torch::kLong)).squeeze(1);
        return nets::gaussianLogProb(a, b, act);
    };

    std::vector<std::unique_ptr<RlEnv>> envs;
    std::vector<std::mt19937_64> envRng;
    for (int e = 0; e < E; ++e) {
        envs.push_back(task.makeEnv());
        envRng.emplace_back(rng());
    }
    RunningNorm norm(D);
    const int actCols = discrete ? 1 : A;
    std::vector<float> rawObs(static_cast<size_t>(E * obsDim)), obsBuf(static_cast<size_t>(N * D)),
        actBuf(static_cast<size_t>(N * actCols)), logpBuf(static_cast<size_t>(N)),
        valBuf(static_cast<size_t>(N)), rewBuf(static_cast<size_t>(N)),
        advBuf(static_cast<size_t>(N)), retBuf(static_cast<size_t>(N)),
        lastObs(static_cast<size_t>(obsDim)), envAction(static_cast<size_t>(A));
    std::vector<std::uint8_t> doneBuf(static_cast<size_t>(N));
    for (int e = 0; e < E; ++e)
        envs[static_cast<size_t>(e)]->reset(
            envRng[static_cast<size_t>(e)],
            std::span<float>(rawObs.data() + e * obsDim, static_cast<size_t>(obsDim)));
    std::vector<double> episodeReturn(static_cast<size_t>(E), 0.0);
    std::vector<int> episodeLength(static_cast<size_t>(E), 0);
    std::deque<std::pair<double, int>> recent;
    int episodes = 0;

    // The networks' input before normalisation: the observation, or its features.
    auto input = [&](const float* raw, int rows) {
        auto t = torch::from_blob(const_cast<float*>(raw), {rows, obsDim}, torch::kFloat32);
        return featureMap ? (*featureMap)(t).contiguous() : t.clone();
    };
    auto normalise = [&](const torch::Tensor& t) {
        if (!m_c.normalizeObservations)
            return t;
        return torch::clamp((t - norm.meanTensor()) / norm.stdTensor(), -10.0, 10.0);
    };
    auto normalised = [&](const float* raw, int rows) { return normalise(input(raw, rows)); };

    TrainedPolicy result;
    auto& stats = result.stats;
    std::vector<int64_t> order(static_cast<size_t>(N));
    std::iota(order.begin(), order.end(), 0);
    std::int64_t stepsDone = 0;
    while (stepsDone < m_c.steps) {
        if (stop.stop_requested())
            throw Cancelled();
        // Collect a rollout: one batched forward per step for all environments.
        for (int t = 0; t < T; ++t) {
            // Every step: a rollout of many environments or long ones takes seconds.
            if (stop.stop_requested())
                throw Cancelled();
            auto f0 = Clock::now();
            torch::Tensor x, sampled, logp, value;
            {
                torch::NoGradGuard noGrad;
                const auto in = input(rawObs.data(), E);
                if (m_c.normalizeObservations)
                    norm.update(in.data_ptr<float>(), E, D);
                x = normalise(in);
                auto [a, b] = heads(x);
                value = critic.forward(x).squeeze(1);
                if (discrete) {
                    const auto probs = torch::softmax(a.to(torch::kFloat64), 1).contiguous();
                    const double* p = probs.data_ptr<double>();
                    sampled = torch::empty({E, 1}, torch::kFloat32);
                    std::uniform_real_distribution<double> uniform(0.0, 1.0);
                    for (int e = 0; e < E; ++e) {
                        double u = uniform(rng), acc = 0.0;
                        int k = 0;
                        for (; k < A - 1; ++k) {
                            acc += p[e * A + k];
                            if (u < acc)
                                break;
                        }
                        sampled[e][0] = static_cast<float>(k);
                    }
                } else {
                    sampled = a + torch::exp(b) * nets::standardNormal(E, A, rng);
                }
                logp = logProbOf(a, b, sampled);
            }
            std::memcpy(obsBuf.data() + t * E * D, x.data_ptr<float>(),
                        sizeof(float) * static_cast<size_t>(E * D));
            std::memcpy(actBuf.data() + t * E * actCols, sampled.contiguous().data_ptr<float>(),
                        sizeof(float) * static_cast<size_t>(E * actCols));
            std::memcpy(logpBuf.data() + t * E, logp.contiguous().data_ptr<float>(),
                        sizeof(float) * static_cast<size_t>(E));
            std::memcpy(valBuf.data() + t * E, value.contiguous().data_ptr<float>(),
                        sizeof(float) * static_cast<size_t>(E));
            auto e0 = Clock::now();
            stats.forwardSeconds += std::chrono::duration<double>(e0 - f0).count();
            for (int e = 0; e < E; ++e) {
                const float* act = actBuf.data() + (t * E + e) * actCols;
                for (int j = 0; j < actCols; ++j)
                    envAction[static_cast<size_t>(j)] =
                        discrete ? act[j] : std::clamp(act[j], -1.0f, 1.0f);
                auto* env = envs[static_cast<size_t>(e)].get();
                std::span<float> obs(rawObs.data() + e * obsDim, static_cast<size_t>(obsDim));
                const auto step = env->step(
                    std::span<const float>(envAction.data(), static_cast<size_t>(actCols)),
                    envRng[static_cast<size_t>(e)], obs);
                const size_t k = static_cast<size_t>(t * E + e);
                rewBuf[k] = static_cast<float>(step.reward);
                doneBuf[k] = (step.terminated || step.truncated) ? 1 : 0;
                episodeReturn[static_cast<size_t>(e)] += step.reward;
                episodeLength[static_cast<size_t>(e)] += 1;
                if (step.truncated) {
                    // Time limits are not part of the task: bootstrap from the last observation.
                    torch::NoGradGuard noGrad;
                    std::copy(obs.begin(), obs.end(), lastObs.begin());
                    const auto v = critic.forward(normalised(lastObs.data(), 1)).item<float>();
                    rewBuf[k] += static_cast<float>(m_gamma * v);
                }
                if (doneBuf[k]) {
                    recent.emplace_back(episodeReturn[static_cast<size_t>(e)],
                                        episodeLength[static_cast<size_t>(e)]);
                    if (recent.size() > 100)
                        recent.pop_front();
                    ++episodes;
                    episodeReturn[static_cast<size_t>(e)] = 0.0;
                    episodeLength[static_cast<size_t>(e)] = 0;
                    env->reset(envRng[static_cast<size_t>(e)], obs);
                }
            }
            stats.envSeconds += since(e0);
        }
        stepsDone += N;
        if (stop.stop_requested())
            throw Cancelled();

        const auto u0 = Clock::now();
        std::vector<float> nextValues(static_cast<size_t>(E));
        {
            torch::NoGradGuard noGrad;
            const auto v = critic.forward(normalised(rawObs.data(), E)).squeeze(1).contiguous();
            std::memcpy(nextValues.data(), v.data_ptr<float>(),
                        sizeof(float) * static_cast<size_t>(E));
        }
        computeGae(T, E, rewBuf, valBuf, doneBuf, nextValues, m_gamma, m_c.gaeLambda, advBuf,
                   retBuf);

        const auto obsT = torch::from_blob(obsBuf.data(), {N, D}, torch::kFloat32);
        const auto actT = torch::from_blob(actBuf.data(), {N, actCols}, torch::kFloat32);
        const auto logpT = torch::from_blob(logpBuf.data(), {N}, torch::kFloat32);
        const auto advT = torch::from_blob(advBuf.data(), {N}, torch::kFloat32);
        const auto retT = torch::from_blob(retBuf.data(), {N}, torch::kFloat32);
        double pgSum = 0.0, vSum = 0.0, entSum = 0.0, clipSum = 0.0;
        int batches = 0;
        const int mb = std::min(m_c.minibatch, N);
        for (int epoch = 0; epoch < m_c.epochs; ++epoch) {
            std::shuffle(order.begin(), order.end(), rng);
            for (int first = 0; first + mb <= N; first += mb) {
                if (stop.stop_requested())
                    throw Cancelled();
                const auto idx = torch::from_blob(order.data() + first, {mb}, torch::kInt64);
                const auto x = obsT.index_select(0, idx);
                const auto act = actT.index_select(0, idx);
                auto adv = advT.index_select(0, idx);
                if (m_c.normalizeAdvantages && mb > 1)
                    adv = (adv - adv.mean()) / (adv.std() + 1e-8);
                auto [a, b] = heads(x);
                const auto logp = logProbOf(a, b, act);
                const auto ratio = torch::exp(logp - logpT.index_select(0, idx));
                const auto pg =
                    -torch::min(ratio * adv,
                                torch::clamp(ratio, 1.0 - m_c.clip, 1.0 + m_c.clip) * adv)
                         .mean();
                const auto v = critic.forward(x).squeeze(1);
                const auto vl = torch::mse_loss(v, retT.index_select(0, idx));
                const auto ent =
                    discrete ? nets::categoricalEntropy(a).mean() : nets::gaussianEntropy(b).mean();
                const auto loss = pg + m_c.valueCoef * vl - m_c.entropyCoef * ent;
                optimizer.zero_grad();
                loss.backward();
                torch::nn::utils::clip_grad_norm_(params, m_c.maxGradNorm);
                optimizer.step();
                pgSum += pg.item<double>();
                vSum += vl.item<double>();
                entSum += ent.item<double>();
                clipSum +=
                    ((ratio - 1.0).abs() > m_c.clip).to(torch::kFloat32).mean().item<double>();
                ++batches;
                ++stats.updates;
            }
        }
        stats.updateSeconds += since(u0);

        TrainProgress point;
        point.steps = stepsDone;
        point.totalSteps = m_c.steps;
        point.episodes = episodes;
        for (const auto& [ret, len] : recent) {
            point.meanEpisodeReturn += ret / static_cast<double>(recent.size());
            point.meanEpisodeLength += len / static_cast<double>(recent.size());
        }
        if (batches > 0) {
            point.policyLoss = pgSum / batches;
            point.valueLoss = vSum / batches;
            point.entropy = entSum / batches;
            point.extra = clipSum / batches;
        }
        stats.curve.push_back(point);
        if (progress)
            progress(point);
    }
    stats.envSteps = stepsDone;

    nets::ActorExport ex;
    ex.env = task.envName();
    ex.obsDim = obsDim;
    if (features) {
        ex.featuresName = features->name;
        ex.featuresBody = features->body;
        ex.cellsRows = features->cellsRows;
        ex.cellsCols = features->cellsCols;
    }
    ex.discrete = discrete;
    ex.actionDim = A;
    ex.squash = false;
    ex.learner = "ppo";
    ex.actor = actor.clone();
    ex.stateDependentStd = m_c.stateDependentStd;
    if (logStdParam.defined())
        ex.logStd = logStdParam.detach().clone();
    if (m_c.normalizeObservations) {
        ex.obsMean = norm.meanTensor();
        ex.obsStd = norm.stdTensor();
        ex.obsClip = 10.0;
    }
    result.network = std::make_shared<policy::TorchScriptPolicy>(
        policy::TorchScriptPolicy::fromModule(nets::exportActor(ex), "<trained ppo policy>"));
    stats.seconds = since(started);
    return result;
}

} // namespace

std::unique_ptr<Learner> makePpoLearner(const PpoConfig& config, double gamma)
{
    return std::make_unique<PpoLearner>(config, gamma);
}

} // namespace ltlens::learn
