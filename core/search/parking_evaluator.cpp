#include "parking_evaluator.h"

#include "ctf_training.h"
#include "exec/seeding.h"
#include "learn/rl/gaussian_kl.h"
#include "learn/rl/parking_task.h"
#include "logic/printers.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>

namespace ltlens::search {

namespace ep = env::parking;

namespace {

constexpr int kBatch = 16; // environments stepped side by side, one forward for all

double secondsSince(std::chrono::steady_clock::time_point t)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Runs `episodes` episodes of the policy's mean action, kBatch at a time; `visit` sees every
// state before the policy acts in it, `finished` every ended episode.
template <typename Visit, typename Finished>
void rollOut(const policy::TorchScriptPolicy& policy, const learn::ParkingTask& task,
             std::mt19937_64& rng, const Visit& visit, const Finished& finished,
             const std::function<bool()>& enough)
{
    std::vector<std::unique_ptr<learn::ParkingEnv>> envs;
    policy::ObservationBatch obs(kBatch, ep::kObservationSize);
    std::vector<double> returns(kBatch, 0.0);
    for (int k = 0; k < kBatch; ++k) {
        envs.push_back(std::make_unique<learn::ParkingEnv>(task));
        envs.back()->reset(rng, std::span<float>(obs.row(k).data(), ep::kObservationSize));
    }
    std::vector<bool> running(kBatch, true);
    while (std::any_of(running.begin(), running.end(), [](bool r) { return r; })) {
        const policy::GaussianBatch g = policy.gaussian(obs);
        for (int k = 0; k < kBatch; ++k) {
            if (!running[static_cast<size_t>(k)])
                continue;
            learn::ParkingEnv& env = *envs[static_cast<size_t>(k)];
            visit(env.state());
            const std::array<float, 2> action = {static_cast<float>(g.mean(k, 0)),
                                                 static_cast<float>(g.mean(k, 1))};
            const auto obsRow = std::span<float>(obs.row(k).data(), ep::kObservationSize);
            const auto step = env.step(action, rng, obsRow);
            returns[static_cast<size_t>(k)] += step.reward;
            if (step.terminated || step.truncated) {
                finished(env, returns[static_cast<size_t>(k)]);
                returns[static_cast<size_t>(k)] = 0.0;
                if (enough())
                    running[static_cast<size_t>(k)] = false;
                else
                    env.reset(rng, obsRow);
            }
        }
    }
}

policy::ObservationBatch observationsOf(const std::vector<ep::State>& states)
{
    policy::ObservationBatch obs(static_cast<Eigen::Index>(states.size()), ep::kObservationSize);
    for (size_t k = 0; k < states.size(); ++k)
        ep::encodeObservation(
            states[k], 0.0,
            std::span<float>(obs.row(static_cast<Eigen::Index>(k)).data(), ep::kObservationSize));
    return obs;
}

double meanEntropy(const policy::GaussianBatch& g, Eigen::Index row)
{
    double h = 0.0;
    for (Eigen::Index d = 0; d < g.logStd.cols(); ++d)
        h += gaussianEntropy(g.logStd(row, d));
    return h / static_cast<double>(g.logStd.cols());
}

std::span<const double> rowOf(const Eigen::MatrixXd& m, Eigen::Index r, std::vector<double>& buf)
{
    buf.resize(static_cast<size_t>(m.cols()));
    for (Eigen::Index c = 0; c < m.cols(); ++c)
        buf[static_cast<size_t>(c)] = m(r, c);
    return buf;
}

const double kMaxEntropy = 0.5 * (1.0 + std::log(2.0 * std::numbers::pi * 100.0)); // sigma 10

} // namespace

double gaussianEntropy(double logStd)
{
    return 0.5 * (1.0 + std::log(2.0 * std::numbers::pi)) + logStd;
}

ParkingSample sampleTargetStates(const policy::TorchScriptPolicy& target,
                                 const learn::ParkingTask& task, int count, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::vector<ep::State> pool;
    const size_t wanted = static_cast<size_t>(count) + static_cast<size_t>(count) / 2;
    rollOut(
        target, task, rng, [&](const ep::State& s) { pool.push_back(s); },
        [](const learn::ParkingEnv&, double) {}, [&] { return pool.size() >= wanted; });
    // A seeded partial Fisher-Yates shuffle picks `count` of them.
    for (size_t k = 0; k < static_cast<size_t>(count); ++k) {
        std::uniform_int_distribution<size_t> pick(k, pool.size() - 1);
        std::swap(pool[k], pool[pick(rng)]);
    }
    pool.resize(static_cast<size_t>(count));
    ParkingSample sample;
    sample.observations = observationsOf(pool);
    sample.states = std::move(pool);
    return sample;
}

EpisodeEnd episodeEnd(int automatonState, bool crashed)
{
    if (automatonState == automaton::Fspa::kGoal)
        return EpisodeEnd::Goal;
    if (automatonState == automaton::Fspa::kTrap || crashed)
        return EpisodeEnd::Trap;
    return EpisodeEnd::TimeLimit;
}

ParkingEpisodes rollParkingEpisodes(const policy::TorchScriptPolicy& policy,
                                    const learn::ParkingTask& task, int episodes,
                                    std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    ParkingEpisodes out;
    int done = 0;
    rollOut(
        policy, task, rng, [](const ep::State&) {},
        [&](const learn::ParkingEnv& env, double ret) {
            if (done >= episodes)
                return;
            ++done;
            out.meanReturn += ret;
            const EpisodeEnd end = episodeEnd(env.automatonState(), env.crashed());
            out.goalProbability += end == EpisodeEnd::Goal ? 1.0 : 0.0;
            out.trapProbability += end == EpisodeEnd::Trap ? 1.0 : 0.0;
            out.crashProbability += env.crashed() ? 1.0 : 0.0;
            out.meanLength += env.state().t;
        },
        [&] { return done >= episodes; });
    const double n = std::max(1, done);
    out.meanReturn /= n;
    out.goalProbability /= n;
    out.trapProbability /= n;
    out.crashProbability /= n;
    out.meanLength /= n;
    return out;
}

learn::TrainedPolicy trainParkingPolicy(const Experiment& experiment,
                                        const logic::Explanation& spec,
                                        const LearnerConfig& learner, std::uint64_t seed,
                                        std::stop_token stop,
                                        const learn::ProgressCallback& progress)
{
    if (learner.type == "soft-vi")
        throw InputError("learner.type: soft-vi needs an enumerable environment; parking is "
                         "continuous (use ppo or sac)");
    const learn::ParkingTask task(spec, experiment.predicates, experiment.reward);
    return makeLearner(learner)->train(task, seed, stop, progress);
}

struct ParkingEvaluator::Scored {
    CandidateEvaluation evaluation;
    std::vector<int> states;
    std::vector<double> weight;
    std::vector<double> kl;
    policy::GaussianBatch candidate;
};

ParkingEvaluator::ParkingEvaluator(const Experiment& experiment,
                                   std::shared_ptr<const policy::TorchScriptPolicy> target,
                                   std::optional<logic::Explanation> targetSpec)
    : m_experiment(experiment)
    , m_targetPolicy(std::move(target))
    , m_targetSpec(std::move(targetSpec))
    , m_names(experiment.predicates.names())
{
    if (m_experiment.evaluation.states == EvaluationStates::TargetVisits)
        throw InputError("evaluation.states = target-visits needs an exact model; parking samples "
                         "states from target rollouts (use all, candidate-non-trap or "
                         "both-non-trap)");
    if (m_experiment.evaluation.states == EvaluationStates::BothNonTrap && !m_targetSpec)
        throw InputError("evaluation.states = both-non-trap needs the target's spec (target.spec)");
    m_targetPolicy->requireShape("parking", ep::kObservationSize, policy::ActionKind::Gaussian,
                                 ep::kActionDim);
    const learn::ParkingTask targetTask(m_targetSpec, m_experiment.predicates, m_experiment.reward);
    m_sample = sampleTargetStates(*m_targetPolicy, targetTask, m_experiment.evaluation.samples,
                                  exec::deriveSeed(m_experiment.learner.seed, "target-states"));
    m_target = m_targetPolicy->gaussian(m_sample.observations);
    for (Eigen::Index r = 0; r < m_target.mean.rows(); ++r)
        m_targetEntropy.push_back(meanEntropy(m_target, r));
    if (m_targetSpec)
        for (const auto& s : m_sample.states)
            m_targetRhoG.push_back(targetTask.partRobustness(s).second);
}

ParkingEvaluator::~ParkingEvaluator() = default;

std::vector<int> ParkingEvaluator::evaluationStates(const logic::Explanation& e) const
{
    const auto mode = m_experiment.evaluation.states;
    const learn::ParkingTask task(e, m_experiment.predicates, m_experiment.reward);
    std::vector<int> out;
    for (size_t k = 0; k < m_sample.states.size(); ++k) {
        if (mode != EvaluationStates::All && task.partRobustness(m_sample.states[k]).second <= 0.0)
            continue;
        if (mode == EvaluationStates::BothNonTrap && m_targetRhoG[k] <= 0.0)
            continue;
        out.push_back(static_cast<int>(k));
    }
    return out;
}

ParkingEvaluator::Scored ParkingEvaluator::score(const logic::Explanation& e,
                                                 std::stop_token stop) const
{
    const auto start = std::chrono::steady_clock::now();
    Scored out;
    CandidateEvaluation& r = out.evaluation;
    r.canonical = logic::canonicalize(e);
    r.key = logic::canonicalKey(r.canonical);
    r.spec = logic::toReference(r.canonical, m_names);
    r.learner = m_experiment.learner.type;
    out.states = evaluationStates(r.canonical);
    if (out.states.empty()) {
        // Nothing to compare: not worth a training (about a minute). No return is measured.
        r.wkl = kNoStatesWkl;
        r.utility = -r.wkl;
        r.passedFilter = false;
        r.seconds = secondsSince(start);
        return out;
    }

    // The paper's pipeline: N_rep replicates, the most entropic on the evaluation states kept
    // (or, with learner.keep_replicate "best-return", the one with the highest return).
    const LearnerConfig& lc = m_experiment.learner;
    const int replicates = lc.type == "sac" ? lc.sac.replicates : lc.ppo.replicates;
    const bool byReturn = lc.keepReplicate == LearnerConfig::KeepReplicate::BestReturn;
    const learn::ParkingTask task(r.canonical, m_experiment.predicates, m_experiment.reward);
    const auto episodeSeed = exec::deriveSeed(lc.seed, r.spec + "#episodes");
    double best = -std::numeric_limits<double>::infinity();
    std::shared_ptr<const policy::TorchScriptPolicy> kept;
    std::optional<ParkingEpisodes> keptEpisodes;
    for (int rep = 0; rep < replicates; ++rep) {
        const auto seed = exec::deriveSeed(lc.seed, r.spec + "#" + std::to_string(rep));
        auto trained = trainParkingPolicy(m_experiment, r.canonical, lc, seed, stop);
        auto g = trained.network->gaussian(m_sample.observations);
        r.sweeps += trained.stats.updates;
        double score = 0.0;
        std::optional<ParkingEpisodes> episodes;
        if (byReturn) {
            // The same episodes (seed) for every replicate, so that returns compare fairly.
            episodes = rollParkingEpisodes(*trained.network, task, m_experiment.evaluation.episodes,
                                           episodeSeed);
            score = episodes->meanReturn;
        } else {
            for (int s : out.states)
                score += meanEntropy(g, s);
            score /= std::max<size_t>(1, out.states.size());
        }
        if (score > best) {
            best = score;
            kept = trained.network;
            keptEpisodes = std::move(episodes);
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
    const bool reverse = m_experiment.evaluation.kl == KlDirection::TargetCandidate;
    // A tanh-squashing target (SAC) executes tanh(x), never a clipped x: there the pre-squash KL
    // is the exact one (tanh is a bijection), for squashing candidates.
    const bool clipped = m_experiment.evaluation.clippedKl && !m_targetPolicy->info().squash;
    std::vector<double> bufA, bufB, bufC, bufD;
    double weightSum = 0.0, entropy = 0.0;
    for (int s : out.states) {
        const auto tm = rowOf(m_target.mean, s, bufA), ts = rowOf(m_target.logStd, s, bufB);
        const auto cm = rowOf(out.candidate.mean, s, bufC),
                   cs = rowOf(out.candidate.logStd, s, bufD);
        const auto kl = [clipped](auto mp, auto sp, auto mq, auto sq) {
            return clipped ? learn::clippedGaussianKlPerDimension(mp, sp, mq, sq)
                           : learn::gaussianKlPerDimension(mp, sp, mq, sq);
        };
        out.kl.push_back(reverse ? kl(tm, ts, cm, cs) : kl(cm, cs, tm, ts));
        const double w =
            m_experiment.evaluation.weighted
                ? std::max(0.0, 1.0 - m_targetEntropy[static_cast<size_t>(s)] / kMaxEntropy)
                : 1.0;
        out.weight.push_back(w);
        weightSum += w;
        entropy += meanEntropy(out.candidate, s) / kMaxEntropy;
    }
    // All weights zero (a target wider than sigma 10 everywhere): fall back to equal weights.
    if (weightSum <= 0.0) {
        std::fill(out.weight.begin(), out.weight.end(), 1.0);
        weightSum = static_cast<double>(out.weight.size());
    }
    r.wkl = 0.0;
    for (size_t k = 0; k < out.kl.size(); ++k) {
        out.weight[k] /= weightSum;
        r.wkl += out.weight[k] * out.kl[k];
    }
    r.evaluatedStates = static_cast<int>(out.states.size());
    r.utility = -r.wkl;
    r.entropy = entropy / static_cast<double>(out.states.size());
    r.klSeconds = secondsSince(klStart);

    const auto returnStart = std::chrono::steady_clock::now();
    if (stop.stop_requested())
        throw Cancelled();
    const auto episodes =
        keptEpisodes
            ? *keptEpisodes
            : rollParkingEpisodes(*kept, task, m_experiment.evaluation.episodes, episodeSeed);
    r.expectedReturn = episodes.meanReturn;
    r.goalProbability = episodes.goalProbability;
    r.trapProbability = episodes.trapProbability;
    r.meanLength = episodes.meanLength;
    r.passedFilter = r.expectedReturn > m_experiment.evaluation.returnThreshold;
    r.returnSeconds = secondsSince(returnStart);
    r.seconds = secondsSince(start);
    return out;
}

CandidateEvaluation ParkingEvaluator::evaluate(const logic::Explanation& e,
                                               std::stop_token stop) const
{
    return score(e, stop).evaluation;
}

StateBreakdown ParkingEvaluator::breakdown(const logic::Explanation& e, std::stop_token stop) const
{
    Scored s = score(e, stop);
    StateBreakdown b;
    b.states = s.states;
    b.weight = s.weight;
    b.kl = s.kl;
    for (size_t k = 0; k < s.states.size(); ++k) {
        b.contribution.push_back(s.weight[k] * s.kl[k]);
        // Gaussians as (mean..., log-std...) per state; the GUI draws them as densities.
        const Eigen::Index r = s.states[k];
        std::vector<double> target, candidate;
        for (Eigen::Index d = 0; d < ep::kActionDim; ++d) {
            target.push_back(m_target.mean(r, d));
            candidate.push_back(s.candidate.mean(r, d));
        }
        for (Eigen::Index d = 0; d < ep::kActionDim; ++d) {
            target.push_back(m_target.logStd(r, d));
            candidate.push_back(s.candidate.logStd(r, d));
        }
        b.targetProbabilities.push_back(std::move(target));
        b.candidateProbabilities.push_back(std::move(candidate));
    }
    return b;
}

} // namespace ltlens::search
