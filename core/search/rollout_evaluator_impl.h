#pragma once

// The definitions behind rollout_evaluator.h, included only by the files that instantiate it
// for one environment (parking_evaluator.cpp, navigation_evaluator.cpp).

#include "exec/seeding.h"
#include "learn/rl/gaussian_kl.h"
#include "logic/printers.h"
#include "rollout_evaluator.h"
#include "util/errors.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>

namespace ltlens::search {

namespace rollout_detail {

constexpr int kBatch = 16; // environments stepped side by side, one forward for all

inline double secondsSince(std::chrono::steady_clock::time_point t)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Runs episodes of the policy's mean action, kBatch at a time; `visit` sees every state before
// the policy acts in it, `finished` every ended episode, until `enough` says so.
template <class World, typename Visit, typename Finished>
void rollOut(const policy::TorchScriptPolicy& policy, const typename World::Task& task,
             std::mt19937_64& rng, const Visit& visit, const Finished& finished,
             const std::function<bool()>& enough, std::stop_token stop)
{
    using Env = typename World::Env;
    constexpr int kObs = World::kObservationSize;
    std::vector<std::unique_ptr<Env>> envs;
    policy::ObservationBatch obs(kBatch, kObs);
    std::vector<double> returns(kBatch, 0.0);
    for (int k = 0; k < kBatch; ++k) {
        envs.push_back(std::make_unique<Env>(task));
        envs.back()->reset(rng, std::span<float>(obs.row(k).data(), kObs));
    }
    std::vector<bool> running(kBatch, true);
    std::array<float, World::kActionDim> action{};
    while (std::any_of(running.begin(), running.end(), [](bool r) { return r; })) {
        // Once per batched step: a million sampled states or episodes take minutes.
        if (stop.stop_requested())
            throw Cancelled();
        const policy::GaussianBatch g = policy.gaussian(obs);
        for (int k = 0; k < kBatch; ++k) {
            const auto i = static_cast<size_t>(k);
            if (!running[i])
                continue;
            Env& env = *envs[i];
            visit(env.state());
            for (int d = 0; d < World::kActionDim; ++d)
                action[static_cast<size_t>(d)] = static_cast<float>(g.mean(k, d));
            const auto obsRow = std::span<float>(obs.row(k).data(), kObs);
            const auto step = env.step(action, rng, obsRow);
            returns[i] += step.reward;
            if (step.terminated || step.truncated) {
                finished(env, returns[i]);
                returns[i] = 0.0;
                if (enough())
                    running[i] = false;
                else
                    env.reset(rng, obsRow);
            }
        }
    }
}

template <class World>
policy::ObservationBatch observationsOf(const std::vector<typename World::State>& states)
{
    constexpr int kObs = World::kObservationSize;
    policy::ObservationBatch obs(static_cast<Eigen::Index>(states.size()), kObs);
    for (size_t k = 0; k < states.size(); ++k)
        World::encode(states[k],
                      std::span<float>(obs.row(static_cast<Eigen::Index>(k)).data(), kObs));
    return obs;
}

inline double meanEntropy(const policy::GaussianBatch& g, Eigen::Index row)
{
    double h = 0.0;
    for (Eigen::Index d = 0; d < g.logStd.cols(); ++d)
        h += gaussianEntropy(g.logStd(row, d));
    return h / static_cast<double>(g.logStd.cols());
}

inline std::span<const double> rowOf(const Eigen::MatrixXd& m, Eigen::Index r,
                                     std::vector<double>& buf)
{
    buf.resize(static_cast<size_t>(m.cols()));
    for (Eigen::Index c = 0; c < m.cols(); ++c)
        buf[static_cast<size_t>(c)] = m(r, c);
    return buf;
}

inline const double kMaxEntropy = 0.5 * (1.0 + std::log(2.0 * std::numbers::pi * 100.0));

} // namespace rollout_detail

template <class World>
SampledStates<typename World::State> sampleTargetStates(const policy::TorchScriptPolicy& target,
                                                        const typename World::Task& task, int count,
                                                        std::uint64_t seed, std::stop_token stop)
{
    using State = typename World::State;
    std::mt19937_64 rng(seed);
    std::vector<State> pool;
    const size_t wanted = static_cast<size_t>(count) + static_cast<size_t>(count) / 2;
    rollout_detail::rollOut<World>(
        target, task, rng, [&](const State& s) { pool.push_back(s); },
        [](const typename World::Env&, double) {}, [&] { return pool.size() >= wanted; }, stop);
    // A seeded partial Fisher-Yates shuffle picks `count` of them.
    for (size_t k = 0; k < static_cast<size_t>(count); ++k) {
        std::uniform_int_distribution<size_t> pick(k, pool.size() - 1);
        std::swap(pool[k], pool[pick(rng)]);
    }
    pool.resize(static_cast<size_t>(count));
    SampledStates<State> sample;
    sample.observations = rollout_detail::observationsOf<World>(pool);
    sample.states = std::move(pool);
    return sample;
}

template <class World>
RolloutEpisodes rollEpisodes(const policy::TorchScriptPolicy& policy,
                             const typename World::Task& task, int episodes, std::uint64_t seed,
                             std::stop_token stop)
{
    std::mt19937_64 rng(seed);
    RolloutEpisodes out;
    int done = 0;
    rollout_detail::rollOut<World>(
        policy, task, rng, [](const typename World::State&) {},
        [&](const typename World::Env& env, double ret) {
            if (done >= episodes)
                return;
            ++done;
            out.meanReturn += ret;
            const EpisodeEnd end = episodeEnd(env.automatonState(), World::envEnded(env));
            out.goalProbability += end == EpisodeEnd::Goal ? 1.0 : 0.0;
            out.trapProbability += end == EpisodeEnd::Trap ? 1.0 : 0.0;
            out.crashProbability += World::crashed(env) ? 1.0 : 0.0;
            out.arrivalProbability += World::arrived(env) ? 1.0 : 0.0;
            out.meanLength += env.state().t;
        },
        [&] { return done >= episodes; }, stop);
    const double n = std::max(1, done);
    out.meanReturn /= n;
    out.goalProbability /= n;
    out.trapProbability /= n;
    out.crashProbability /= n;
    out.arrivalProbability /= n;
    out.meanLength /= n;
    return out;
}

template <class World>
struct RolloutEvaluator<World>::Scored {
    CandidateEvaluation evaluation;
    std::vector<int> states;
    std::vector<double> weight;
    std::vector<double> kl;
    policy::GaussianBatch candidate;
};

// The comparison of one trained candidate with the target on the evaluation states.
template <class World>
struct RolloutEvaluator<World>::Comparison {
    std::vector<double> kl;
    std::vector<double> weight; // normalised to sum 1
    double wkl = 0.0;
    double entropy = 0.0; // the candidate's mean normalised entropy
};

template <class World>
RolloutEvaluator<World>::RolloutEvaluator(const Experiment& experiment,
                                          std::shared_ptr<const policy::TorchScriptPolicy> target,
                                          std::optional<logic::Explanation> targetSpec,
                                          std::stop_token stop)
    : m_experiment(experiment)
    , m_targetPolicy(std::move(target))
    , m_targetSpec(std::move(targetSpec))
    , m_names(experiment.predicates.names())
{
    const std::string name = World::kName;
    if (m_experiment.evaluation.states == EvaluationStates::TargetVisits)
        throw InputError("evaluation.states = target-visits needs an exact model; " + name +
                         " samples states from target rollouts (use all, candidate-non-trap or "
                         "both-non-trap)");
    if (m_experiment.evaluation.states == EvaluationStates::BothNonTrap && !m_targetSpec)
        throw InputError("evaluation.states = both-non-trap needs the target's spec (target.spec)");
    m_targetPolicy->requireShape(name, World::kObservationSize, policy::ActionKind::Gaussian,
                                 World::kActionDim);
    m_labels = std::make_shared<const Task>(World::task(std::nullopt, m_experiment));
    const Task targetTask = World::task(m_targetSpec, m_experiment);
    m_sample = sampleTargetStates<World>(
        *m_targetPolicy, targetTask, m_experiment.evaluation.samples,
        exec::deriveSeed(m_experiment.learner.seed, "target-states"), stop);
    m_target = m_targetPolicy->gaussian(m_sample.observations);
    for (Eigen::Index r = 0; r < m_target.mean.rows(); ++r)
        m_targetEntropy.push_back(rollout_detail::meanEntropy(m_target, r));
    if (m_targetSpec)
        for (const auto& s : m_sample.states)
            m_targetRhoG.push_back(World::rhoG(targetTask, s));
}

template <class World>
RolloutEvaluator<World>::~RolloutEvaluator() = default;

template <class World>
std::string RolloutEvaluator<World>::describeState(int s) const
{
    return World::describe(m_sample.states.at(static_cast<size_t>(s)));
}

template <class World>
env::Scene RolloutEvaluator<World>::sceneOfState(int s) const
{
    return World::scene(m_sample.states.at(static_cast<size_t>(s)));
}

template <class World>
void RolloutEvaluator<World>::predicateRobustness(int s, std::span<double> rho) const
{
    World::robustness(*m_labels, m_sample.states.at(static_cast<size_t>(s)), rho);
}

template <class World>
std::vector<int> RolloutEvaluator<World>::evaluationStates(const logic::Explanation& e) const
{
    const auto mode = m_experiment.evaluation.states;
    const Task task = World::task(e, m_experiment);
    std::vector<int> out;
    for (size_t k = 0; k < m_sample.states.size(); ++k) {
        if (mode != EvaluationStates::All && World::rhoG(task, m_sample.states[k]) <= 0.0)
            continue;
        if (mode == EvaluationStates::BothNonTrap && m_targetRhoG[k] <= 0.0)
            continue;
        out.push_back(static_cast<int>(k));
    }
    return out;
}

template <class World>
typename RolloutEvaluator<World>::Comparison
RolloutEvaluator<World>::compare(const policy::GaussianBatch& candidate,
                                 const std::vector<int>& states) const
{
    using namespace rollout_detail;
    Comparison c;
    const bool reverse = m_experiment.evaluation.kl == KlDirection::TargetCandidate;
    // A tanh-squashing target (SAC) executes tanh(x), never a clipped x: there the pre-squash KL
    // is the exact one (tanh is a bijection), for squashing candidates.
    const bool clipped = m_experiment.evaluation.clippedKl && !m_targetPolicy->info().squash;
    std::vector<double> bufA, bufB, bufC, bufD;
    double weightSum = 0.0, entropy = 0.0;
    for (int s : states) {
        const auto tm = rowOf(m_target.mean, s, bufA), ts = rowOf(m_target.logStd, s, bufB);
        const auto cm = rowOf(candidate.mean, s, bufC), cs = rowOf(candidate.logStd, s, bufD);
        const auto kl = [clipped](auto mp, auto sp, auto mq, auto sq) {
            return clipped ? learn::clippedGaussianKlPerDimension(mp, sp, mq, sq)
                           : learn::gaussianKlPerDimension(mp, sp, mq, sq);
        };
        c.kl.push_back(reverse ? kl(tm, ts, cm, cs) : kl(cm, cs, tm, ts));
        const double w =
            m_experiment.evaluation.weighted
                ? std::max(0.0, 1.0 - m_targetEntropy[static_cast<size_t>(s)] / kMaxEntropy)
                : 1.0;
        c.weight.push_back(w);
        weightSum += w;
        entropy += meanEntropy(candidate, s) / kMaxEntropy;
    }
    // All weights zero (a target wider than sigma 10 everywhere): fall back to equal weights.
    if (weightSum <= 0.0) {
        std::fill(c.weight.begin(), c.weight.end(), 1.0);
        weightSum = static_cast<double>(c.weight.size());
    }
    for (size_t k = 0; k < c.kl.size(); ++k) {
        c.weight[k] /= weightSum;
        c.wkl += c.weight[k] * c.kl[k];
    }
    c.entropy = entropy / static_cast<double>(std::max<size_t>(1, states.size()));
    return c;
}

template <class World>
typename RolloutEvaluator<World>::Scored RolloutEvaluator<World>::score(const logic::Explanation& e,
                                                                        std::stop_token stop) const
{
    using namespace rollout_detail;
    const auto start = std::chrono::steady_clock::now();
    Scored out;
    CandidateEvaluation& r = out.evaluation;
    r.canonical = logic::canonicalize(e);
    r.key = logic::canonicalKey(r.canonical);
    r.spec = logic::toReference(r.canonical, m_names);
    r.learner = m_experiment.learner.type;
    out.states = evaluationStates(r.canonical);
    if (out.states.empty()) {
        // Nothing to compare: not worth a training (a minute or more). No return is measured.
        r.wkl = kNoStatesWkl;
        r.utility = -r.wkl;
        r.passedFilter = false;
        r.seconds = secondsSince(start);
        return out;
    }

    // The paper's pipeline: N_rep replicates, the most entropic on the evaluation states kept
    // (or, by learner.keep_replicate, the one with the highest return or the lowest wKL).
    const LearnerConfig& lc = m_experiment.learner;
    const int replicates = lc.type == "sac" ? lc.sac.replicates : lc.ppo.replicates;
    const bool byReturn = lc.keepReplicate == LearnerConfig::KeepReplicate::BestReturn;
    const bool byUtility = lc.keepReplicate == LearnerConfig::KeepReplicate::BestUtility;
    const Task task = World::task(r.canonical, m_experiment);
    const auto episodeSeed = lc.candidateSeed(r.spec, "episodes");
    double best = -std::numeric_limits<double>::infinity();
    std::shared_ptr<const policy::TorchScriptPolicy> kept;
    std::optional<RolloutEpisodes> keptEpisodes;
    std::optional<Comparison> keptComparison;
    for (int rep = 0; rep < replicates; ++rep) {
        const auto seed = lc.candidateSeed(r.spec, std::to_string(rep));
        auto trained = trainRlPolicy(task, lc, seed, stop);
        auto g = trained.network->gaussian(m_sample.observations);
        r.sweeps += trained.stats.updates;
        double score = 0.0;
        std::optional<RolloutEpisodes> episodes;
        std::optional<Comparison> comparison;
        if (byReturn) {
            // The same episodes (seed) for every replicate, so that returns compare fairly.
            episodes = rollEpisodes<World>(*trained.network, task, m_experiment.evaluation.episodes,
                                           episodeSeed, stop);
            score = episodes->meanReturn;
        }
        if (replicates > 1 || byUtility)
            comparison = compare(g, out.states);
        if (replicates > 1) {
            r.replicateWkl.push_back(comparison->wkl);
            r.replicateEntropy.push_back(comparison->entropy);
        }
        if (byUtility) {
            score = -comparison->wkl;
        } else if (!byReturn) {
            for (int s : out.states)
                score += meanEntropy(g, s);
            score /= static_cast<double>(std::max<size_t>(1, out.states.size()));
        }
        if (score > best) {
            best = score;
            r.keptReplicate = rep;
            kept = trained.network;
            keptEpisodes = std::move(episodes);
            keptComparison = std::move(comparison);
            out.candidate = std::move(g);
            r.curveSteps.clear();
            r.curveReturns.clear();
            for (const auto& p : trained.stats.curve) {
                r.curveSteps.push_back(static_cast<float>(p.steps));
                r.curveReturns.push_back(static_cast<float>(p.meanEpisodeReturn));
            }
        }
    }
    r.solveSeconds = secondsSince(start);

    const auto klStart = std::chrono::steady_clock::now();
    Comparison c = keptComparison ? std::move(*keptComparison) : compare(out.candidate, out.states);
    out.kl = std::move(c.kl);
    out.weight = std::move(c.weight);
    r.wkl = c.wkl;
    r.evaluatedStates = static_cast<int>(out.states.size());
    r.utility = -r.wkl;
    r.entropy = c.entropy;
    r.klSeconds = secondsSince(klStart);

    const auto returnStart = std::chrono::steady_clock::now();
    if (stop.stop_requested())
        throw Cancelled();
    const auto episodes =
        keptEpisodes
            ? *keptEpisodes
            : rollEpisodes<World>(*kept, task, m_experiment.evaluation.episodes, episodeSeed, stop);
    r.expectedReturn = episodes.meanReturn;
    r.goalProbability = episodes.goalProbability;
    r.trapProbability = episodes.trapProbability;
    r.meanLength = episodes.meanLength;
    r.passedFilter = r.expectedReturn > m_experiment.evaluation.returnThreshold;
    r.returnSeconds = secondsSince(returnStart);
    r.seconds = secondsSince(start);
    return out;
}

template <class World>
CandidateEvaluation RolloutEvaluator<World>::evaluate(const logic::Explanation& e,
                                                      std::stop_token stop) const
{
    return score(e, stop).evaluation;
}

template <class World>
StateBreakdown RolloutEvaluator<World>::breakdown(const logic::Explanation& e,
                                                  std::stop_token stop) const
{
    Scored s = score(e, stop);
    StateBreakdown b;
    b.evaluation = s.evaluation;
    b.states = s.states;
    b.weight = s.weight;
    b.kl = s.kl;
    for (size_t k = 0; k < s.states.size(); ++k) {
        b.contribution.push_back(s.weight[k] * s.kl[k]);
        // Gaussians as (mean..., log-std...) per state; the GUI draws them as densities.
        const Eigen::Index r = s.states[k];
        std::vector<double> target, candidate;
        for (Eigen::Index d = 0; d < World::kActionDim; ++d) {
            target.push_back(m_target.mean(r, d));
            candidate.push_back(s.candidate.mean(r, d));
        }
        for (Eigen::Index d = 0; d < World::kActionDim; ++d) {
            target.push_back(m_target.logStd(r, d));
            candidate.push_back(s.candidate.logStd(r, d));
        }
        b.targetProbabilities.push_back(std::move(target));
        b.candidateProbabilities.push_back(std::move(candidate));
    }
    return b;
}

} // namespace ltlens::search
