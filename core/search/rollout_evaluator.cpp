#include "rollout_evaluator.h"

#include "branch_rollouts.h"
#include "categorical.h"
#include "env/registry.h"
#include "exec/seeding.h"
#include "learn/rl/gaussian_kl.h"
#include "learn/rl/training_report.h"
#include "logic/printers.h"
#include "rollout_support.h"
#include "rollouts.h"
#include "util/errors.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

namespace ltlens::search {

using namespace rollout;

namespace {

struct Visited {
    std::vector<double> state;
    int t = 0;
    std::vector<float> observation;
    std::vector<double> features;
};

} // namespace

learn::ProductTask productTaskOf(const Experiment& experiment,
                                 const std::optional<logic::Explanation>& spec,
                                 learn::ProductTask::Reward kind)
{
    const auto& environment = experiment.environment;
    if (!environment.simulator)
        throw InputError(environment.name() + " has an exact model, not a simulator");
    return learn::ProductTask(environment.simulator, environment.name(), spec,
                              experiment.predicates, experiment.reward, kind);
}

SampledStates sampleTargetStates(const policy::TorchScriptPolicy& target,
                                 const learn::ProductTask& task, int count, std::uint64_t seed,
                                 std::stop_token stop)
{
    std::mt19937_64 rng(seed);
    std::vector<Visited> pool;
    const size_t wanted = static_cast<size_t>(count) + static_cast<size_t>(count) / 2;
    PolicyActions actions(target, task.actionSpace().discrete());
    rollOut(
        actions, task, rng,
        [&](int, const learn::ProductEnv& env, std::span<const float> obs) {
            const auto f = env.features();
            pool.push_back({env.simulator().saveState(), env.simulator().time(),
                            std::vector<float>(obs.begin(), obs.end()),
                            std::vector<double>(f.begin(), f.end())});
        },
        [](int, const learn::ProductEnv&, double) {}, [&] { return pool.size() >= wanted; }, stop);
    // A seeded partial Fisher-Yates shuffle picks `count` of them.
    for (size_t k = 0; k < static_cast<size_t>(count); ++k) {
        std::uniform_int_distribution<size_t> pick(k, pool.size() - 1);
        std::swap(pool[k], pool[pick(rng)]);
    }
    pool.resize(static_cast<size_t>(count));
    SampledStates sample;
    sample.observations.resize(count, task.obsDim());
    sample.features.resize(count, task.featureCount());
    for (int k = 0; k < count; ++k) {
        Visited& v = pool[static_cast<size_t>(k)];
        for (int c = 0; c < task.obsDim(); ++c)
            sample.observations(k, c) = v.observation[static_cast<size_t>(c)];
        for (int c = 0; c < task.featureCount(); ++c)
            sample.features(k, c) = v.features[static_cast<size_t>(c)];
        sample.times.push_back(v.t);
        sample.states.push_back(std::move(v.state));
    }
    return sample;
}

RolloutEpisodes rollEpisodes(const policy::TorchScriptPolicy& policy,
                             const learn::ProductTask& task, int episodes, std::uint64_t seed,
                             std::stop_token stop)
{
    std::mt19937_64 rng(seed);
    RolloutEpisodes out;
    int done = 0;
    PolicyActions actions(policy, task.actionSpace().discrete());
    rollOut(
        actions, task, rng, {},
        [&](int, const learn::ProductEnv& env, double ret) {
            if (done >= episodes)
                return;
            ++done;
            out.meanReturn += ret;
            const EpisodeEnd end = episodeEnd(env.automatonState(), env.lastStep().ended);
            out.goalProbability += end == EpisodeEnd::Goal ? 1.0 : 0.0;
            out.trapProbability += end == EpisodeEnd::Trap ? 1.0 : 0.0;
            out.crashProbability += env.lastStep().failure ? 1.0 : 0.0;
            out.arrivalProbability += env.lastStep().success ? 1.0 : 0.0;
            out.meanLength += env.simulator().time();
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

// The comparison of one trained candidate with the target on the evaluation states.
struct RolloutEvaluator::Comparison {
    std::vector<double> kl;
    std::vector<double> weight; // normalised to sum 1
    double wkl = 0.0;
    double entropy = 0.0; // the candidate's mean normalised entropy
};

RolloutEvaluator::RolloutEvaluator(const Experiment& experiment,
                                   std::shared_ptr<const policy::TorchScriptPolicy> target,
                                   std::optional<logic::Explanation> targetSpec,
                                   std::stop_token stop)
    : m_experiment(experiment)
    , m_targetPolicy(std::move(target))
    , m_targetSpec(std::move(targetSpec))
    , m_names(experiment.predicates.names())
{
    const std::string name = m_experiment.environment.name();
    if (m_experiment.evaluation.states == EvaluationStates::TargetVisits)
        throw InputError("evaluation.states = target-visits needs an exact model; " + name +
                         " samples states from target rollouts (use all, candidate-non-trap or "
                         "both-non-trap)");
    if (m_experiment.evaluation.states == EvaluationStates::BothNonTrap && !m_targetSpec)
        throw InputError("evaluation.states = both-non-trap needs the target's spec (target.spec)");
    m_labels =
        std::make_shared<const learn::ProductTask>(productTaskOf(m_experiment, std::nullopt));
    const learn::ActionSpace space = m_labels->actionSpace();
    m_discrete = space.discrete();
    m_targetPolicy->requireShape(
        name, m_labels->obsDim(),
        m_discrete ? policy::ActionKind::Discrete : policy::ActionKind::Gaussian, space.size);
    const learn::ProductTask targetTask = productTaskOf(m_experiment, m_targetSpec);
    m_sample = guarded(m_experiment.environment, "while sampling the target's states", [&] {
        return sampleTargetStates(*m_targetPolicy, targetTask, m_experiment.evaluation.samples,
                                  exec::deriveSeed(m_experiment.learner.seed, "target-states"),
                                  stop);
    });
    if (m_discrete) {
        m_targetLogProbs = m_targetPolicy->logProbabilities(m_sample.observations);
        const double hMax = std::log(static_cast<double>(std::max(2, space.size)));
        for (Eigen::Index r = 0; r < m_targetLogProbs.rows(); ++r)
            m_targetEntropy.push_back(entropyOfRow(m_targetLogProbs, r) / hMax);
    } else {
        m_targetGaussian = m_targetPolicy->gaussian(m_sample.observations);
        for (Eigen::Index r = 0; r < m_targetGaussian.mean.rows(); ++r)
            m_targetEntropy.push_back(meanEntropy(m_targetGaussian, r));
    }
    std::vector<double> buf;
    if (m_targetSpec)
        for (Eigen::Index k = 0; k < m_sample.features.rows(); ++k)
            m_targetRhoG.push_back(
                targetTask.partRobustness(rowOf(m_sample.features, k, buf)).second);
    // The gap's return filter reads the target's own episodes, so a gap run records them.
    const bool byGap = m_experiment.evaluation.score == ScoreKind::OptimalityGap;
    if (m_experiment.evaluation.fidelity || byGap)
        recordFidelityEpisodes(targetTask, stop);
    if (byGap)
        recordGapBranches(targetTask, stop);
}

void RolloutEvaluator::recordFidelityEpisodes(const learn::ProductTask& targetTask,
                                              std::stop_token stop)
{
    // The target sees what it was trained to see: its own formula's automaton state where the
    // environment shows it (episodes then end at that formula's verdict too); elsewhere episodes
    // run until the environment ends them or the time limit, whatever any formula says.
    const learn::ProductTask& task =
        m_labels->environment().observesAutomaton() && m_targetSpec ? targetTask : *m_labels;
    const int episodes = m_experiment.evaluation.episodes;
    const auto seed = m_experiment.learner.seed;
    guarded(m_experiment.environment, "while rolling out fidelity episodes", [&] {
        m_targetEpisodes = recordPolicyEpisodes(*m_targetPolicy, task, episodes,
                                                exec::deriveSeed(seed, "fidelity-target"), stop);
        m_uniformEpisodes = recordUniformEpisodes(*m_labels, episodes,
                                                  exec::deriveSeed(seed, "fidelity-uniform"), stop);
        return 0;
    });
}

void RolloutEvaluator::addFidelity(CandidateEvaluation& r, const learn::ProductTask& task) const
{
    if (m_targetEpisodes.size() == 0)
        return;
    r.targetSatisfaction = satisfactionRate(m_targetEpisodes, task);
    r.uniformSatisfaction = satisfactionRate(m_uniformEpisodes, task);
    r.fidelityEpisodes = m_targetEpisodes.size();
}

RolloutEvaluator::~RolloutEvaluator() = default;

std::vector<std::string> RolloutEvaluator::actionNames() const
{
    return env::actionLabels(m_labels->actionSpace());
}

std::string RolloutEvaluator::describeState(int s) const
{
    auto sim = m_labels->environment().makeSimulator();
    sim->loadState(m_sample.states.at(static_cast<size_t>(s)));
    return sim->caption();
}

env::Scene RolloutEvaluator::sceneOfState(int s) const
{
    auto sim = m_labels->environment().makeSimulator();
    sim->loadState(m_sample.states.at(static_cast<size_t>(s)));
    return sim->scene();
}

void RolloutEvaluator::predicateRobustness(int s, std::span<double> rho) const
{
    std::vector<double> buf;
    m_labels->robustness(rowOf(m_sample.features, s, buf), rho);
}

double RolloutEvaluator::targetNormalisedEntropy(int s) const
{
    const double h = m_targetEntropy[static_cast<size_t>(s)];
    return m_discrete ? h : h / kMaxEntropy;
}

double RolloutEvaluator::stateWeight(int s) const
{
    return m_experiment.evaluation.weighted ? std::max(0.0, 1.0 - targetNormalisedEntropy(s)) : 1.0;
}

std::vector<int> RolloutEvaluator::evaluationStates(const logic::Explanation& e) const
{
    const auto mode = m_experiment.evaluation.states;
    const learn::ProductTask task = productTaskOf(m_experiment, e);
    std::vector<int> out;
    std::vector<double> buf;
    for (Eigen::Index k = 0; k < m_sample.features.rows(); ++k) {
        if (mode != EvaluationStates::All &&
            task.partRobustness(rowOf(m_sample.features, k, buf)).second <= 0.0)
            continue;
        if (mode == EvaluationStates::BothNonTrap && m_targetRhoG[static_cast<size_t>(k)] <= 0.0)
            continue;
        out.push_back(static_cast<int>(k));
    }
    return out;
}

RolloutEvaluator::Comparison RolloutEvaluator::compare(const Distributions& candidate,
                                                       const std::vector<int>& states) const
{
    Comparison c;
    const bool reverse = m_experiment.evaluation.kl == KlDirection::TargetCandidate;
    // A tanh-squashing target (SAC) executes tanh(x), never a clipped x: there the pre-squash KL
    // is the exact one (tanh is a bijection), for squashing candidates.
    const bool clipped = m_experiment.evaluation.clippedKl && !m_targetPolicy->info().squash;
    const double hMax =
        std::log(static_cast<double>(std::max<Eigen::Index>(2, candidate.logProbs.cols())));
    std::vector<double> bufA, bufB, bufC, bufD;
    double weightSum = 0.0, entropy = 0.0;
    for (int s : states) {
        if (m_discrete) {
            const auto& cp = candidate.logProbs;
            c.kl.push_back(reverse ? categoricalKl(m_targetLogProbs, cp, s)
                                   : categoricalKl(cp, m_targetLogProbs, s));
            entropy += entropyOfRow(cp, s) / hMax;
        } else {
            const auto& g = candidate.gaussian;
            const auto tm = rowOf(m_targetGaussian.mean, s, bufA);
            const auto ts = rowOf(m_targetGaussian.logStd, s, bufB);
            const auto cm = rowOf(g.mean, s, bufC), cs = rowOf(g.logStd, s, bufD);
            const auto kl = [clipped](auto mp, auto sp, auto mq, auto sq) {
                return clipped ? learn::clippedGaussianKlPerDimension(mp, sp, mq, sq)
                               : learn::gaussianKlPerDimension(mp, sp, mq, sq);
            };
            c.kl.push_back(reverse ? kl(tm, ts, cm, cs) : kl(cm, cs, tm, ts));
            entropy += meanEntropy(g, s) / kMaxEntropy;
        }
        const double w = stateWeight(s);
        c.weight.push_back(w);
        weightSum += w;
    }
    // All weights zero (a target at maximal entropy everywhere): fall back to equal weights.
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

// The candidate's canonical form, evaluation states and fidelity; kNoStatesWkl without states.
RolloutEvaluator::Scored RolloutEvaluator::prepare(const logic::Explanation& e,
                                                   const learn::ProductTask& task) const
{
    Scored out;
    CandidateEvaluation& r = out.evaluation;
    r.canonical = logic::canonicalize(e);
    r.key = logic::canonicalKey(r.canonical);
    r.spec = logic::toReference(r.canonical, m_names);
    r.learner = m_experiment.learner.type;
    out.states = evaluationStates(r.canonical);
    addFidelity(r, task);
    if (out.states.empty()) {
        // Nothing to compare: not worth a training (a minute or more). No return is measured.
        r.wkl = kNoStatesWkl;
        r.utility = -r.wkl;
        r.passedFilter = false;
    }
    return out;
}

RolloutEvaluator::Scored RolloutEvaluator::score(const logic::Explanation& e,
                                                 std::stop_token stop) const
{
    const auto start = std::chrono::steady_clock::now();
    const learn::ProductTask task = productTaskOf(m_experiment, logic::canonicalize(e));
    if (m_branches)
        return scoreByGap(e, task, stop);
    Scored out = prepare(e, task);
    if (out.states.empty()) {
        out.evaluation.seconds = secondsSince(start);
        return out;
    }
    // The paper's pipeline: N_rep replicates, seeds derived from the formula.
    const LearnerConfig& lc = m_experiment.learner;
    const int replicates = lc.type == "sac" ? lc.sac.replicates : lc.ppo.replicates;
    std::vector<learn::TrainedPolicy> trained;
    for (int rep = 0; rep < replicates; ++rep)
        trained.push_back(trainRlPolicy(task, lc,
                                        lc.candidateSeed(out.evaluation.spec, std::to_string(rep)),
                                        stop, learn::currentTrainingReport()));
    out.evaluation.solveSeconds = secondsSince(start);
    judgeInto(out, task, trained, stop);
    out.evaluation.seconds = secondsSince(start);
    return out;
}

CandidateEvaluation RolloutEvaluator::judge(const logic::Explanation& e,
                                            const std::vector<learn::TrainedPolicy>& replicates,
                                            std::stop_token stop, ReturnEstimate estimate) const
{
    return guarded(m_experiment.environment, "on candidate " + logic::toReference(e, m_names), [&] {
        const auto start = std::chrono::steady_clock::now();
        const learn::ProductTask task = productTaskOf(m_experiment, logic::canonicalize(e));
        Scored out = prepare(e, task);
        if (!out.states.empty()) {
            if (replicates.empty())
                throw std::invalid_argument("RolloutEvaluator::judge: no replicate to score");
            // The trainings' own time: a session's wall time since it started would count the
            // other candidates' rounds too.
            for (const auto& t : replicates)
                out.evaluation.solveSeconds +=
                    t.stats.envSeconds + t.stats.forwardSeconds + t.stats.updateSeconds;
            judgeInto(out, task, replicates, stop, estimate);
        }
        out.evaluation.seconds = out.evaluation.solveSeconds + secondsSince(start);
        return out.evaluation;
    });
}

// Keeps one of the trained replicates (the most entropic on the evaluation states, or by
// learner.keep_replicate the one with the highest return or the lowest wKL) and scores it.
void RolloutEvaluator::judgeInto(Scored& out, const learn::ProductTask& task,
                                 const std::vector<learn::TrainedPolicy>& trainedReplicates,
                                 std::stop_token stop, ReturnEstimate estimate) const
{
    CandidateEvaluation& r = out.evaluation;
    const LearnerConfig& lc = m_experiment.learner;
    const int replicates = static_cast<int>(trainedReplicates.size());
    const bool byReturn = lc.keepReplicate == LearnerConfig::KeepReplicate::BestReturn;
    const bool byUtility = lc.keepReplicate == LearnerConfig::KeepReplicate::BestUtility;
    const auto episodeSeed = lc.candidateSeed(r.spec, "episodes");
    const double hMax = std::log(static_cast<double>(std::max(2, task.actionSpace().size)));
    double best = -std::numeric_limits<double>::infinity();
    std::shared_ptr<const policy::TorchScriptPolicy> kept;
    std::optional<RolloutEpisodes> keptEpisodes;
    std::optional<Comparison> keptComparison;
    for (int rep = 0; rep < replicates; ++rep) {
        const auto& trained = trainedReplicates[static_cast<size_t>(rep)];
        Distributions d;
        if (m_discrete)
            d.logProbs = trained.network->logProbabilities(m_sample.observations);
        else
            d.gaussian = trained.network->gaussian(m_sample.observations);
        r.sweeps += trained.stats.updates;
        double score = 0.0;
        std::optional<RolloutEpisodes> episodes;
        std::optional<Comparison> comparison;
        if (byReturn) {
            // The same episodes (seed) for every replicate, so that returns compare fairly.
            episodes = rollEpisodes(*trained.network, task, m_experiment.evaluation.episodes,
                                    episodeSeed, stop);
            score = episodes->meanReturn;
        }
        if (replicates > 1 || byUtility)
            comparison = compare(d, out.states);
        if (replicates > 1) {
            r.replicateWkl.push_back(comparison->wkl);
            r.replicateEntropy.push_back(comparison->entropy);
        }
        if (byUtility) {
            score = -comparison->wkl;
        } else if (!byReturn) {
            for (int s : out.states)
                score +=
                    m_discrete ? entropyOfRow(d.logProbs, s) / hMax : meanEntropy(d.gaussian, s);
            score /= static_cast<double>(std::max<size_t>(1, out.states.size()));
        }
        if (score > best) {
            best = score;
            r.keptReplicate = rep;
            kept = trained.network;
            keptEpisodes = std::move(episodes);
            keptComparison = std::move(comparison);
            out.candidate = std::move(d);
            r.curveSteps.clear();
            r.curveReturns.clear();
            for (const auto& p : trained.stats.curve) {
                r.curveSteps.push_back(static_cast<float>(p.steps));
                r.curveReturns.push_back(static_cast<float>(p.meanEpisodeReturn));
            }
            r.trainedSteps = trained.stats.envSteps;
        }
    }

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
    if (estimate == ReturnEstimate::Skip && !keptEpisodes) {
        const double notMeasured = std::numeric_limits<double>::quiet_NaN();
        r.expectedReturn = r.goalProbability = r.trapProbability = r.meanLength = notMeasured;
        r.passedFilter = true;
        return;
    }
    const auto episodes = keptEpisodes ? *keptEpisodes
                                       : rollEpisodes(*kept, task, m_experiment.evaluation.episodes,
                                                      episodeSeed, stop);
    setEpisodeFigures(r, episodes, m_experiment.evaluation.returnThreshold);
    r.returnSeconds = secondsSince(returnStart);
}

CandidateEvaluation RolloutEvaluator::evaluate(const logic::Explanation& e,
                                               std::stop_token stop) const
{
    return guarded(m_experiment.environment, "on candidate " + logic::toReference(e, m_names),
                   [&] { return score(e, stop).evaluation; });
}

StateBreakdown RolloutEvaluator::breakdown(const logic::Explanation& e, std::stop_token stop) const
{
    Scored s = guarded(m_experiment.environment, "on candidate " + logic::toReference(e, m_names),
                       [&] { return score(e, stop); });
    StateBreakdown b;
    b.evaluation = s.evaluation;
    b.states = s.states;
    b.weight = s.weight;
    b.kl = s.kl;
    for (size_t k = 0; k < s.states.size(); ++k) {
        b.contribution.push_back(s.weight[k] * s.kl[k]);
        const Eigen::Index r = s.states[k];
        std::vector<double> target, candidate;
        if (m_discrete) {
            for (Eigen::Index a = 0; a < m_targetLogProbs.cols(); ++a) {
                target.push_back(std::exp(m_targetLogProbs(r, a)));
                candidate.push_back(std::exp(s.candidate.logProbs(r, a)));
            }
        } else {
            // Gaussians as (mean..., log-std...) per state; the GUI draws them as densities.
            const auto& g = s.candidate.gaussian;
            for (Eigen::Index d = 0; d < g.mean.cols(); ++d) {
                target.push_back(m_targetGaussian.mean(r, d));
                candidate.push_back(g.mean(r, d));
            }
            for (Eigen::Index d = 0; d < g.mean.cols(); ++d) {
                target.push_back(m_targetGaussian.logStd(r, d));
                candidate.push_back(g.logStd(r, d));
            }
        }
        b.targetProbabilities.push_back(std::move(target));
        b.candidateProbabilities.push_back(std::move(candidate));
    }
    return b;
}

} // namespace ltlens::search
