// SAC (twin critics with target networks, automatic entropy tuning, tanh-squashed Gaussian
// actor, replay buffer) with optional hindsight relabelling ("future" strategy). Includes torch.
#include "learner.h"
#include "policy/policy_file.h"
#include "session_learner.h"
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

    // The arrays grow with the transitions until the capacity is reached: a racing candidate
    // trained for a fraction of its budget holds only what it has seen.
    ReplayBuffer(std::int64_t cap, int d, int a, int g)
        : obsDim(d)
        , actDim(a)
        , goalDim(g)
        , capacity(cap)
    {}
    size_t slot(std::int64_t abs) const { return static_cast<size_t>(abs % capacity); }
    std::int64_t oldest() const { return std::max<std::int64_t>(0, count - capacity); }
    void grow()
    {
        const auto n = static_cast<size_t>(count + 1);
        obs.resize(n * static_cast<size_t>(obsDim));
        next.resize(n * static_cast<size_t>(obsDim));
        act.resize(n * static_cast<size_t>(actDim));
        reward.resize(n);
        achieved.resize(n * static_cast<size_t>(std::max(goalDim, 1)));
        terminated.resize(n);
        envEnded.resize(n);
        episodeEnd.resize(n, -1);
    }
    void add(const float* o, const float* a, const RlEnv::Step& s, const float* n, const float* ach)
    {
        if (count < capacity)
            grow();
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

// One SAC training, continued step by step: networks, optimisers, replay buffer, the
// environment and the random streams live here, so that training to N steps in one call or in
// several gives the same policy. The buffer's capacity and the curve's spacing follow the
// configured steps, not the steps of one call.
class SacSession final : public TrainingSession {
public:
    SacSession(const SacConfig& config, double gamma, const RlTask& task, std::uint64_t seed,
               std::stop_token stop);
    void trainTo(std::int64_t steps, std::stop_token stop,
                 const ProgressCallback& progress) override;
    std::int64_t stepsDone() const override { return m_step; }
    TrainedPolicy policy() const override;

private:
    std::pair<torch::Tensor, torch::Tensor> heads(const torch::Tensor& x) const;
    void act();
    void gradientStep();
    void sampleBatch();
    void report(std::int64_t stepsSoFar, const ProgressCallback& progress);

    const SacConfig m_c;
    const double m_gamma;
    const RlTask& m_task;
    const Clock::time_point m_started;
    std::mt19937_64 m_rng;
    bool m_her;
    int m_D, m_A, m_G;
    GoalLayout m_goal;
    nets::Mlp m_actor, m_q1, m_q2, m_q1Target, m_q2Target;
    torch::Tensor m_logAlpha;
    double m_targetEntropy;
    std::unique_ptr<torch::optim::Adam> m_actorOpt, m_criticOpt, m_alphaOpt;
    ReplayBuffer m_buffer;
    std::unique_ptr<RlEnv> m_env;
    std::mt19937_64 m_envRng;
    std::vector<float> m_obs, m_nextObs, m_action, m_ach;
    std::int64_t m_episodeFirst = 0;
    double m_episodeReturn = 0.0;
    int m_episodeLength = 0, m_episodes = 0;
    std::deque<std::pair<double, int>> m_recent;
    std::int64_t m_reportEvery;
    double m_lastCritic = 0.0, m_lastActor = 0.0, m_lastEntropy = 0.0;
    std::vector<float> m_bObs, m_bNext, m_bAct, m_bRew, m_bTerm;
    double m_relabelShare;
    std::int64_t m_step = 0;
    TrainStats m_stats;
};

SacSession::SacSession(const SacConfig& config, double gamma, const RlTask& task,
                       std::uint64_t seed, std::stop_token stop)
    : m_c(config)
    , m_gamma(gamma)
    , m_task(task)
    , m_started(Clock::now())
    , m_rng(seed)
    , m_buffer(1, 1, 1, 0)
{
    at::set_num_threads(1);
    const ActionSpace space = task.actionSpace();
    if (space.discrete())
        throw InputError("learner sac needs continuous actions; environment '" + task.envName() +
                         "' has discrete ones (use ppo or soft-vi)");
    m_her = m_c.her;
    if (m_her && !task.goalConditioned())
        throw InputError("learner.sac.her: environment '" + task.envName() +
                         "' is not goal-conditioned");
    m_D = task.obsDim();
    m_A = space.size;
    m_goal = m_her ? task.goalLayout() : GoalLayout{};
    m_G = m_goal.dim;
    const int D = m_D, A = m_A;

    std::vector<int> actorSizes{D}, criticSizes{D + A};
    actorSizes.insert(actorSizes.end(), m_c.hidden.begin(), m_c.hidden.end());
    criticSizes.insert(criticSizes.end(), m_c.hidden.begin(), m_c.hidden.end());
    actorSizes.push_back(2 * A);
    criticSizes.push_back(1);
    m_actor = nets::Mlp::create(actorSizes, true, 0.01, m_rng, stop);
    m_q1 = nets::Mlp::create(criticSizes, true, 1.0, m_rng, stop);
    m_q2 = nets::Mlp::create(criticSizes, true, 1.0, m_rng, stop);
    m_q1Target = m_q1.clone();
    m_q2Target = m_q2.clone();
    m_logAlpha = torch::full({1}, std::log(m_c.initialAlpha), torch::kFloat32).requires_grad_(true);
    m_targetEntropy = -static_cast<double>(A);
    m_actorOpt = std::make_unique<torch::optim::Adam>(m_actor.parameters(),
                                                      torch::optim::AdamOptions(m_c.learningRate));
    auto criticParams = m_q1.parameters();
    for (auto& p : m_q2.parameters())
        criticParams.push_back(p);
    m_criticOpt = std::make_unique<torch::optim::Adam>(criticParams,
                                                       torch::optim::AdamOptions(m_c.learningRate));
    m_alphaOpt = std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{m_logAlpha},
                                                      torch::optim::AdamOptions(m_c.learningRate));

    m_buffer = ReplayBuffer(std::min<std::int64_t>(m_c.bufferSize, m_c.steps), D, A, m_G);
    m_env = task.makeEnv();
    m_envRng = std::mt19937_64(m_rng());
    m_obs.resize(static_cast<size_t>(D));
    m_nextObs.resize(static_cast<size_t>(D));
    m_action.resize(static_cast<size_t>(A));
    m_ach.resize(static_cast<size_t>(std::max(m_G, 1)));
    m_env->reset(m_envRng, m_obs);
    m_reportEvery = std::max<std::int64_t>(1000, m_c.steps / 100);
    const int B = m_c.batch;
    m_bObs.resize(static_cast<size_t>(B * D));
    m_bNext.resize(static_cast<size_t>(B * D));
    m_bAct.resize(static_cast<size_t>(B * A));
    m_bRew.resize(static_cast<size_t>(B));
    m_bTerm.resize(static_cast<size_t>(B));
    m_relabelShare = m_her ? m_c.herSampledGoals / (m_c.herSampledGoals + 1.0) : 0.0;
}

std::pair<torch::Tensor, torch::Tensor> SacSession::heads(const torch::Tensor& x) const
{
    const auto out = m_actor.forward(x);
    return std::make_pair(out.narrow(1, 0, m_A), torch::clamp(out.narrow(1, m_A, m_A), -20.0, 2.0));
}

// One environment step: uniform actions until learning starts, then the squashed Gaussian.
void SacSession::act()
{
    const auto f0 = Clock::now();
    if (m_step < m_c.learningStarts) {
        std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
        for (auto& a : m_action)
            a = uniform(m_rng);
    } else {
        torch::NoGradGuard noGrad;
        const auto x = torch::from_blob(m_obs.data(), {1, m_D}, torch::kFloat32);
        const auto [mean, logStd] = heads(x);
        const auto a = torch::tanh(mean + torch::exp(logStd) * nets::standardNormal(1, m_A, m_rng))
                           .contiguous();
        std::copy(a.data_ptr<float>(), a.data_ptr<float>() + m_A, m_action.begin());
    }
    const auto e0 = Clock::now();
    m_stats.forwardSeconds += std::chrono::duration<double>(e0 - f0).count();
    const auto s = m_env->step(m_action, m_envRng, m_nextObs);
    if (m_G > 0)
        m_env->achievedGoal(std::span<float>(m_ach.data(), static_cast<size_t>(m_G)));
    m_buffer.add(m_obs.data(), m_action.data(), s, m_nextObs.data(), m_ach.data());
    m_episodeReturn += s.reward;
    ++m_episodeLength;
    if (s.terminated || s.truncated) {
        m_buffer.endEpisode(m_episodeFirst);
        m_recent.emplace_back(m_episodeReturn, m_episodeLength);
        if (m_recent.size() > 100)
            m_recent.pop_front();
        ++m_episodes;
        m_episodeReturn = 0.0;
        m_episodeLength = 0;
        m_episodeFirst = m_buffer.count;
        m_env->reset(m_envRng, m_obs);
    } else {
        m_obs = m_nextObs;
    }
    m_stats.envSeconds += since(e0);
}

// A minibatch from the buffer, a share of it relabelled with goals achieved later (HER).
void SacSession::sampleBatch()
{
    const int B = m_c.batch, D = m_D, A = m_A, G = m_G;
    std::uniform_real_distribution<double> coin(0.0, 1.0);
    std::uniform_int_distribution<std::int64_t> pick(m_buffer.oldest(), m_buffer.count - 1);
    for (int b = 0; b < B; ++b) {
        const std::int64_t t = pick(m_rng);
        const size_t k = m_buffer.slot(t);
        std::copy_n(m_buffer.obs.begin() + static_cast<std::ptrdiff_t>(k * D), D,
                    m_bObs.begin() + b * D);
        std::copy_n(m_buffer.next.begin() + static_cast<std::ptrdiff_t>(k * D), D,
                    m_bNext.begin() + b * D);
        std::copy_n(m_buffer.act.begin() + static_cast<std::ptrdiff_t>(k * A), A,
                    m_bAct.begin() + b * A);
        m_bRew[static_cast<size_t>(b)] = m_buffer.reward[k];
        m_bTerm[static_cast<size_t>(b)] = m_buffer.terminated[k];
        if (m_her && coin(m_rng) < m_relabelShare) {
            const std::int64_t end =
                m_buffer.episodeEnd[k] >= 0 ? m_buffer.episodeEnd[k] : m_buffer.count - 1;
            const std::int64_t f = std::uniform_int_distribution<std::int64_t>(t, end)(m_rng);
            const float* newGoal = m_buffer.achieved.data() + m_buffer.slot(f) * G;
            std::copy_n(newGoal, G, m_bObs.begin() + b * D + m_goal.offset);
            std::copy_n(newGoal, G, m_bNext.begin() + b * D + m_goal.offset);
            const auto r =
                m_task.relabel(std::span<float>(m_bNext.data() + static_cast<size_t>(b * D),
                                                static_cast<size_t>(D)),
                               m_buffer.envEnded[k] != 0);
            m_bRew[static_cast<size_t>(b)] = static_cast<float>(r.reward);
            m_bTerm[static_cast<size_t>(b)] = r.terminated ? 1.0f : 0.0f;
        }
    }
}

// Critic, actor and temperature updates on one minibatch, then the targets' Polyak step.
void SacSession::gradientStep()
{
    const int B = m_c.batch, D = m_D, A = m_A;
    sampleBatch();
    const auto o = torch::from_blob(m_bObs.data(), {B, D}, torch::kFloat32);
    const auto n = torch::from_blob(m_bNext.data(), {B, D}, torch::kFloat32);
    const auto a = torch::from_blob(m_bAct.data(), {B, A}, torch::kFloat32);
    const auto r = torch::from_blob(m_bRew.data(), {B}, torch::kFloat32);
    const auto term = torch::from_blob(m_bTerm.data(), {B}, torch::kFloat32);
    const double alpha = std::exp(m_logAlpha.item<double>());
    torch::Tensor y;
    {
        torch::NoGradGuard noGrad;
        const auto [nm, nls] = heads(n);
        const auto nu = nm + torch::exp(nls) * nets::standardNormal(B, A, m_rng);
        const auto na = torch::tanh(nu);
        const auto nlp = nets::squashedGaussianLogProb(nm, nls, nu);
        const auto na2 = torch::cat({n, na}, 1);
        const auto qt =
            torch::min(m_q1Target.forward(na2), m_q2Target.forward(na2)).squeeze(1) - alpha * nlp;
        y = r + m_gamma * (1.0 - term) * qt;
    }
    const auto oa = torch::cat({o, a}, 1);
    const auto criticLoss = 0.5 * (torch::mse_loss(m_q1.forward(oa).squeeze(1), y) +
                                   torch::mse_loss(m_q2.forward(oa).squeeze(1), y));
    m_criticOpt->zero_grad();
    criticLoss.backward();
    m_criticOpt->step();

    const auto [m, ls] = heads(o);
    const auto u = m + torch::exp(ls) * nets::standardNormal(B, A, m_rng);
    const auto lp = nets::squashedGaussianLogProb(m, ls, u);
    const auto opi = torch::cat({o, torch::tanh(u)}, 1);
    const auto qpi = torch::min(m_q1.forward(opi), m_q2.forward(opi)).squeeze(1);
    const auto actorLoss = (alpha * lp - qpi).mean();
    m_actorOpt->zero_grad();
    actorLoss.backward();
    m_actorOpt->step();

    const auto alphaLoss = -(m_logAlpha * (lp.detach() + m_targetEntropy)).mean();
    m_alphaOpt->zero_grad();
    alphaLoss.backward();
    m_alphaOpt->step();

    nets::polyakUpdate(m_q1Target, m_q1, m_c.tau);
    nets::polyakUpdate(m_q2Target, m_q2, m_c.tau);
    m_lastCritic = criticLoss.item<double>();
    m_lastActor = actorLoss.item<double>();
    m_lastEntropy = -lp.mean().item<double>();
    ++m_stats.updates;
}

void SacSession::report(std::int64_t stepsSoFar, const ProgressCallback& progress)
{
    TrainProgress point;
    point.steps = stepsSoFar;
    point.totalSteps = m_c.steps;
    point.episodes = m_episodes;
    for (const auto& [ret, len] : m_recent) {
        point.meanEpisodeReturn += ret / static_cast<double>(m_recent.size());
        point.meanEpisodeLength += len / static_cast<double>(m_recent.size());
    }
    point.policyLoss = m_lastActor;
    point.valueLoss = m_lastCritic;
    point.entropy = m_lastEntropy;
    point.extra = std::exp(m_logAlpha.item<double>());
    m_stats.curve.push_back(point);
    if (progress)
        progress(point);
}

void SacSession::trainTo(std::int64_t steps, std::stop_token stop, const ProgressCallback& progress)
{
    at::set_num_threads(1);
    for (; m_step < steps; ++m_step) {
        if ((m_step & 255) == 0 && stop.stop_requested())
            throw Cancelled();
        act();
        if (m_step + 1 >= m_c.learningStarts && (m_step + 1) % m_c.trainFrequency == 0) {
            const auto u0 = Clock::now();
            for (int g = 0; g < m_c.gradientSteps; ++g) {
                // Every update: with wide networks or large batches one takes a second or more.
                if (stop.stop_requested())
                    throw Cancelled();
                gradientStep();
            }
            m_stats.updateSeconds += since(u0);
        }
        if ((m_step + 1) % m_reportEvery == 0 || m_step + 1 == m_c.steps)
            report(m_step + 1, progress);
    }
    m_stats.envSteps = m_step;
}

TrainedPolicy SacSession::policy() const
{
    nets::ActorExport ex;
    ex.env = m_task.envName();
    ex.obsDim = m_D;
    ex.discrete = false;
    ex.actionDim = m_A;
    ex.squash = true;
    ex.learner = "sac";
    ex.actor = m_actor.clone();
    ex.stateDependentStd = true;
    TrainedPolicy result;
    result.network = std::make_shared<policy::TorchScriptPolicy>(
        policy::TorchScriptPolicy::fromModule(nets::exportActor(ex), "<trained sac policy>"));
    result.stats = m_stats;
    result.stats.seconds = since(m_started);
    return result;
}

} // namespace

std::unique_ptr<Learner> makeSacLearner(const SacConfig& config, double gamma)
{
    if (config.steps < 1 || config.batch < 1 || config.bufferSize < 1 || config.hidden.empty() ||
        config.trainFrequency < 1 || config.gradientSteps < 0)
        throw InputError("learner.sac: steps, batch, buffer_size, train_frequency and hidden "
                         "must be positive");
    return std::make_unique<SessionLearner<SacConfig, SacSession>>("sac", config, gamma);
}

} // namespace ltlens::learn
