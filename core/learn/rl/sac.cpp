// SAC (twin critics with target networks, automatic entropy tuning, tanh-squashed Gaussian
// actor, replay buffer) with optional hindsight relabelling ("future" strategy). Includes torch.
#include "learner.h"
#include "policy/policy_file.h"
#include "torch_nets.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

namespace ltlens::learn {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t)
{
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// Transitions in a ring. For relabelling, each transition knows the goal its next state achieved,
// whether the environment (not the goal) ended the episode, and the last transition of its
// episode (-1 while the episode runs).
struct ReplayBuffer {
    int obsDim, actDim, goalDim;
    std::int64_t capacity, count = 0;
    std::vector<float> obs, next, act, reward, achieved;
    std::vector<std::uint8_t> terminated, envEnded;
    std::vector<std::int64_t> episodeEnd;

    ReplayBuffer(std::int64_t cap, int d, int a, int g)
        : obsDim(d)
        , actDim(a)
        , goalDim(g)
        , capacity(cap)
        , obs(static_cast<size_t>(cap * d))
        , next(static_cast<size_t>(cap * d))
        , act(static_cast<size_t>(cap * a))
        , reward(static_cast<size_t>(cap))
        , achieved(static_cast<size_t>(cap * std::max(g, 1)))
        , terminated(static_cast<size_t>(cap))
        , envEnded(static_cast<size_t>(cap))
        , episodeEnd(static_cast<size_t>(cap), -1)
    {}
    size_t slot(std::int64_t abs) const { return static_cast<size_t>(abs % capacity); }
    std::int64_t oldest() const { return std::max<std::int64_t>(0, count - capacity); }
    void add(const float* o, const float* a, const RlEnv::Step& s, const float* n, const float* ach)
    {
        const size_t k = slot(count);
        std::copy(o, o + obsDim, obs.begin() + static_cast<std::ptrdiff_t>(k * obsDim));
        std::copy(n, n + obsDim, next.begin() + static_cast<std::ptrdiff_t>(k * obsDim));
        std::copy(a, a + actDim, act.begin() + static_cast<std::ptrdiff_t>(k * actDim));
        if (goalDim > 0)
            std::copy(ach, ach + goalDim,
                      achieved.begin() + static_cast<std::ptrdiff_t>(k * goalDim));
        reward[k] = static_cast<float>(s.reward);
        terminated[k] = s.terminated ? 1 : 0;
        envEnded[k] = s.envEnded ? 1 : 0;
        episodeEnd[k] = -1;
        ++count;
    }
    void endEpisode(std::int64_t firstAbs)
    {
        for (std::int64_t t = std::max(firstAbs, oldest()); t < count; ++t)
            episodeEnd[slot(t)] = count - 1;
    }
};

class SacLearner : public Learner {
public:
    SacLearner(SacConfig config, double gamma)
        : m_c(std::move(config))
        , m_gamma(gamma)
    {
        if (m_c.steps < 1 || m_c.batch < 1 || m_c.bufferSize < 1 || m_c.hidden.empty() ||
            m_c.trainFrequency < 1 || m_c.gradientSteps < 0)
            throw InputError("learner.sac: steps, batch, buffer_size, train_frequency and hidden "
                             "must be positive");
    }
    std::string name() const override { return "sac"; }
    TrainedPolicy train(const RlTask& task, std::uint64_t seed, std::stop_token stop,
                        const ProgressCallback& progress) const override;

private:
    SacConfig m_c;
    double m_gamma;
};

TrainedPolicy SacLearner::train(const RlTask& task, std::uint64_t seed, std::stop_token stop,
                                const ProgressCallback& progress) const
{
    at::set_num_threads(1);
    const auto started = Clock::now();
    const ActionSpace space = task.actionSpace();
    if (space.discrete())
        throw InputError("learner sac needs continuous actions; environment '" + task.envName() +
                         "' has discrete ones (use ppo or soft-vi)");
    const bool her = m_c.her;
    if (her && !task.goalConditioned())
        throw InputError("learner.sac.her: environment '" + task.envName() +
                         "' is not goal-conditioned");
    std::mt19937_64 rng(seed);
    const int D = task.obsDim();
    const int A = space.size;
    const GoalLayout goal = her ? task.goalLayout() : GoalLayout{};
    const int G = goal.dim;

    std::vector<int> actorSizes{D}, criticSizes{D + A};
    actorSizes.insert(actorSizes.end(), m_c.hidden.begin(), m_c.hidden.end());
    criticSizes.insert(criticSizes.end(), m_c.hidden.begin(), m_c.hidden.end());
    actorSizes.push_back(2 * A);
    criticSizes.push_back(1);
    nets::Mlp actor = nets::Mlp::create(actorSizes, true, 0.01, rng, stop);
    nets::Mlp q1 = nets::Mlp::create(criticSizes, true, 1.0, rng, stop);
    nets::Mlp q2 = nets::Mlp::create(criticSizes, true, 1.0, rng, stop);
    nets::Mlp q1Target = q1.clone(), q2Target = q2.clone();
    auto logAlpha =
        torch::full({1}, std::log(m_c.initialAlpha), torch::kFloat32).requires_grad_(true);
    const double targetEntropy = -static_cast<double>(A);
    torch::optim::Adam actorOpt(actor.parameters(), torch::optim::AdamOptions(m_c.learningRate));
    auto criticParams = q1.parameters();
    for (auto& p : q2.parameters())
        criticParams.push_back(p);
    torch::optim::Adam criticOpt(criticParams, torch::optim::AdamOptions(m_c.learningRate));
    torch::optim::Adam alphaOpt({logAlpha}, torch::optim::AdamOptions(m_c.learningRate));

    auto heads = [&](const torch::Tensor& x) {
        const auto out = actor.forward(x);
        return std::make_pair(out.narrow(1, 0, A), torch::clamp(out.narrow(1, A, A), -20.0, 2.0));
    };

    ReplayBuffer buffer(std::min<std::int64_t>(m_c.bufferSize, m_c.steps), D, A, G);
    auto env = task.makeEnv();
    std::mt19937_64 envRng(rng());
    std::vector<float> obs(static_cast<size_t>(D)), nextObs(static_cast<size_t>(D)),
        action(static_cast<size_t>(A)), ach(static_cast<size_t>(std::max(G, 1)));
    env->reset(envRng, obs);
    std::int64_t episodeFirst = 0;
    double episodeReturn = 0.0;
    int episodeLength = 0, episodes = 0;
    std::deque<std::pair<double, int>> recent;

    TrainedPolicy result;
    auto& stats = result.stats;
    const std::int64_t reportEvery = std::max<std::int64_t>(1000, m_c.steps / 100);
    double lastCritic = 0.0, lastActor = 0.0, lastEntropy = 0.0;
    const int B = m_c.batch;
    std::vector<float> bObs(static_cast<size_t>(B * D)), bNext(static_cast<size_t>(B * D)),
        bAct(static_cast<size_t>(B * A)), bRew(static_cast<size_t>(B)),
        bTerm(static_cast<size_t>(B));
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    std::uniform_real_distribution<double> coin(0.0, 1.0);
    const double relabelShare = her ? m_c.herSampledGoals / (m_c.herSampledGoals + 1.0) : 0.0;

    for (std::int64_t step = 0; step < m_c.steps; ++step) {
        if ((step & 255) == 0 && stop.stop_requested())
            throw Cancelled();
        const auto f0 = Clock::now();
        if (step < m_c.learningStarts) {
            for (auto& a : action)
                a = uniform(rng);
        } else {
            torch::NoGradGuard noGrad;
            const auto x = torch::from_blob(obs.data(), {1, D}, torch::kFloat32);
            const auto [mean, logStd] = heads(x);
            const auto a = torch::tanh(mean + torch::exp(logStd) * nets::standardNormal(1, A, rng))
                               .contiguous();
            std::copy(a.data_ptr<float>(), a.data_ptr<float>() + A, action.begin());
        }
        const auto e0 = Clock::now();
        stats.forwardSeconds += std::chrono::duration<double>(e0 - f0).count();
        const auto s = env->step(action, envRng, nextObs);
        if (G > 0)
            env->achievedGoal(std::span<float>(ach.data(), static_cast<size_t>(G)));
        buffer.add(obs.data(), action.data(), s, nextObs.data(), ach.data());
        episodeReturn += s.reward;
        ++episodeLength;
        if (s.terminated || s.truncated) {
            buffer.endEpisode(episodeFirst);
            recent.emplace_back(episodeReturn, episodeLength);
            if (recent.size() > 100)
                recent.pop_front();
            ++episodes;
            episodeReturn = 0.0;
            episodeLength = 0;
            episodeFirst = buffer.count;
            env->reset(envRng, obs);
        } else {
            obs = nextObs;
        }
        stats.envSeconds += since(e0);

        if (step + 1 >= m_c.learningStarts && (step + 1) % m_c.trainFrequency == 0) {
            const auto u0 = Clock::now();
            for (int g = 0; g < m_c.gradientSteps; ++g) {
                // Every update: with wide networks or large batches one takes a second or more.
                if (stop.stop_requested())
                    throw Cancelled();
                std::uniform_int_distribution<std::int64_t> pick(buffer.oldest(), buffer.count - 1);
                for (int b = 0; b < B; ++b) {
                    const std::int64_t t = pick(rng);
                    const size_t k = buffer.slot(t);
                    std::copy_n(buffer.obs.begin() + static_cast<std::ptrdiff_t>(k * D), D,
                                bObs.begin() + b * D);
                    std::copy_n(buffer.next.begin() + static_cast<std::ptrdiff_t>(k * D), D,
                                bNext.begin() + b * D);
                    std::copy_n(buffer.act.begin() + static_cast<std::ptrdiff_t>(k * A), A,
                                bAct.begin() + b * A);
                    bRew[static_cast<size_t>(b)] = buffer.reward[k];
                    bTerm[static_cast<size_t>(b)] = buffer.terminated[k];
                    if (her && coin(rng) < relabelShare) {
                        const std::int64_t end =
                            buffer.episodeEnd[k] >= 0 ? buffer.episodeEnd[k] : buffer.count - 1;
                        const std::int64_t f =
                            std::uniform_int_distribution<std::int64_t>(t, end)(rng);
                        const float* newGoal = buffer.achieved.data() + buffer.slot(f) * G;
                        std::copy_n(newGoal, G, bObs.begin() + b * D + goal.offset);
                        std::copy_n(newGoal, G, bNext.begin() + b * D + goal.offset);
                        const auto r =
                            task.relabel(std::span<float>(bNext.data() + static_cast<size_t>(b * D),
                                                          static_cast<size_t>(D)),
                                         buffer.envEnded[k] != 0);
                        bRew[static_cast<size_t>(b)] = static_cast<float>(r.reward);
                        bTerm[static_cast<size_t>(b)] = r.terminated ? 1.0f : 0.0f;
                    }
                }
                const auto o = torch::from_blob(bObs.data(), {B, D}, torch::kFloat32);
                const auto n = torch::from_blob(bNext.data(), {B, D}, torch::kFloat32);
                const auto a = torch::from_blob(bAct.data(), {B, A}, torch::kFloat32);
                const auto r = torch::from_blob(bRew.data(), {B}, torch::kFloat32);
                const auto term = torch::from_blob(bTerm.data(), {B}, torch::kFloat32);
                const double alpha = std::exp(logAlpha.item<double>());
                torch::Tensor y;
                {
                    torch::NoGradGuard noGrad;
                    const auto [nm, nls] = heads(n);
                    const auto nu = nm + torch::exp(nls) * nets::standardNormal(B, A, rng);
                    const auto na = torch::tanh(nu);
                    const auto nlp = nets::squashedGaussianLogProb(nm, nls, nu);
                    const auto na2 = torch::cat({n, na}, 1);
                    const auto qt =
                        torch::min(q1Target.forward(na2), q2Target.forward(na2)).squeeze(1) -
                        alpha * nlp;
                    y = r + m_gamma * (1.0 - term) * qt;
                }
                const auto oa = torch::cat({o, a}, 1);
                const auto criticLoss = 0.5 * (torch::mse_loss(q1.forward(oa).squeeze(1), y) +
                                               torch::mse_loss(q2.forward(oa).squeeze(1), y));
                criticOpt.zero_grad();
                criticLoss.backward();
                criticOpt.step();

                const auto [m, ls] = heads(o);
                const auto u = m + torch::exp(ls) * nets::standardNormal(B, A, rng);
                const auto lp = nets::squashedGaussianLogProb(m, ls, u);
                const auto opi = torch::cat({o, torch::tanh(u)}, 1);
                const auto qpi = torch::min(q1.forward(opi), q2.forward(opi)).squeeze(1);
                const auto actorLoss = (alpha * lp - qpi).mean();
                actorOpt.zero_grad();
                actorLoss.backward();
                actorOpt.step();

                const auto alphaLoss = -(logAlpha * (lp.detach() + targetEntropy)).mean();
                alphaOpt.zero_grad();
                alphaLoss.backward();
                alphaOpt.step();

                nets::polyakUpdate(q1Target, q1, m_c.tau);
                nets::polyakUpdate(q2Target, q2, m_c.tau);
                lastCritic = criticLoss.item<double>();
                lastActor = actorLoss.item<double>();
                lastEntropy = -lp.mean().item<double>();
                ++stats.updates;
            }
            stats.updateSeconds += since(u0);
        }
        if ((step + 1) % reportEvery == 0 || step + 1 == m_c.steps) {
            TrainProgress point;
            point.steps = step + 1;
            point.totalSteps = m_c.steps;
            point.episodes = episodes;
            for (const auto& [ret, len] : recent) {
                point.meanEpisodeReturn += ret / static_cast<double>(recent.size());
                point.meanEpisodeLength += len / static_cast<double>(recent.size());
            }
            point.policyLoss = lastActor;
            point.valueLoss = lastCritic;
            point.entropy = lastEntropy;
            point.extra = std::exp(logAlpha.item<double>());
            stats.curve.push_back(point);
            if (progress)
                progress(point);
        }
    }
    stats.envSteps = m_c.steps;

    nets::ActorExport ex;
    ex.env = task.envName();
    ex.obsDim = D;
    ex.discrete = false;
    ex.actionDim = A;
    ex.squash = true;
    ex.learner = "sac";
    ex.actor = actor.clone();
    ex.stateDependentStd = true;
    result.network = std::make_shared<policy::TorchScriptPolicy>(
        policy::TorchScriptPolicy::fromModule(nets::exportActor(ex), "<trained sac policy>"));
    stats.seconds = since(started);
    return result;
}

} // namespace

std::unique_ptr<Learner> makeSacLearner(const SacConfig& config, double gamma)
{
    return std::make_unique<SacLearner>(config, gamma);
}

} // namespace ltlens::learn
