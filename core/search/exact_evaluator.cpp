#include "exact_evaluator.h"

#include "categorical.h"
#include "learn/soft_kernels.h"
#include "learner_factory.h"
#include "logic/formula.h"
#include "logic/printers.h"
#include "optimality_gap.h"
#include "util/errors.h"

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace ltlens::search {

Eigen::MatrixXd trainTabularPolicy(const learn::ExactProduct& product,
                                   const logic::Explanation& spec, const LearnerConfig& learner,
                                   const automaton::RewardConfig& reward,
                                   learn::FixedPointStats* stats, std::stop_token stop)
{
    const auto labels = product.label(spec, reward);
    auto solution = product.solve(labels, softViConfig(learner), stop);
    if (stop.stop_requested())
        throw Cancelled();
    if (stats)
        *stats = solution.stats;
    return std::move(solution.logPolicy);
}

PolicyRows policyRows(const Eigen::MatrixXd& logPolicy, learn::Kernels kernels)
{
    PolicyRows rows;
    rows.floored = logPolicy.array().max(kLogFloor);
    rows.probability.resize(logPolicy.rows(), logPolicy.cols());
    learn::expArray(rows.floored.data(), rows.probability.data(), rows.floored.size(), kernels);
    return rows;
}

namespace {

// Soft VI's converged values, where a relative's solve may start.
struct SoftViState final : SolverState {
    Eigen::VectorXd values;
};

} // namespace

struct ExactEvaluator::Solved {
    Eigen::MatrixXd logPolicy;
    learn::ArrivalLabels labels;
    int iterations = 0; // soft VI sweeps (all solves), RL updates
    bool converged = true;
    std::vector<double> residuals;
    double temperature = 0.0;
    learn::TrainStats rlStats;                          // RL learners: the kept replicate's
    std::vector<double> replicateWkl, replicateEntropy; // RL learners with several replicates
    int keptReplicate = 0;
    // evaluation.score = optimality-gap: the gap, its temperature and the target's improved
    // policy; logPolicy stays the candidate's soft-optimal policy, which the return filter judges.
    bool byGap = false;
    double gap = 0.0;
    double gapTemperature = 0.0;
    Eigen::MatrixXd improvedLogPolicy;
    Eigen::VectorXd values; // soft VI: the last solve's, for relatives to start from
};

ExactEvaluator::ExactEvaluator(const Experiment& experiment,
                               std::shared_ptr<const learn::ExactProduct> product,
                               Eigen::MatrixXd targetLogPolicy,
                               std::optional<logic::Explanation> targetSpec, ExactRlTrainer trainRl)
    : m_evaluation(experiment.evaluation)
    , m_learnerConfig(experiment.learner)
    , m_learner(softViConfig(experiment.learner))
    , m_reward(experiment.reward)
    , m_product(std::move(product))
    , m_trainRl(std::move(trainRl))
    , m_targetLogPolicy(std::move(targetLogPolicy))
    , m_targetSpec(std::move(targetSpec))
    , m_names(experiment.predicates.names())
{
    if (m_targetLogPolicy.rows() != m_product->stateCount() ||
        m_targetLogPolicy.cols() != m_product->actionCount())
        throw InputError("target policy: expected action distributions for " +
                         std::to_string(m_product->stateCount()) + " states x " +
                         std::to_string(m_product->actionCount()) + " actions");
    if (m_learnerConfig.type != "soft-vi" && !m_trainRl)
        throw InputError("learner.type: " + m_learnerConfig.type +
                         ": this environment's exact model has no RL task (use soft-vi)");
    if (m_targetLogPolicy.array().isNaN().any())
        throw InputError("target policy: its action distributions contain NaN");
    if (m_evaluation.states == EvaluationStates::BothNonTrap && !m_targetSpec)
        throw InputError("evaluation.states = both-non-trap needs the target's spec (target.spec)");
    const double hMax = std::log(static_cast<double>(m_product->actionCount()));
    // Every action equally likely, for fidelity.
    const Eigen::MatrixXd uniformLogPolicy =
        Eigen::MatrixXd::Constant(m_product->stateCount(), m_product->actionCount(), -hMax);
    m_targetEntropy.resize(m_targetLogPolicy.rows());
    for (Eigen::Index s = 0; s < m_targetLogPolicy.rows(); ++s)
        m_targetEntropy(s) = entropyOfRow(m_targetLogPolicy, s) / hMax;
    auto target = policyRows(m_targetLogPolicy, m_learner.kernels);
    m_targetFloored = std::move(target.floored);
    m_targetProbability = std::move(target.probability);
    m_uniformProbability = uniformLogPolicy.array().exp().matrix();
    if (m_evaluation.states == EvaluationStates::TargetVisits) {
        // The target's episodes end where its own spec says (when known), else at blue's death
        // or the horizon.
        const auto labels =
            m_targetSpec ? m_product->label(*m_targetSpec, m_reward) : m_product->gameLabels();
        m_product->episodeStats(labels, m_targetLogPolicy, &m_targetVisits);
        const double total = m_targetVisits.sum();
        if (total > 0.0)
            m_targetVisits /= total;
    }
}

double ExactEvaluator::baseWeight(int s) const
{
    double w = m_evaluation.weighted ? std::max(0.0, 1.0 - m_targetEntropy(s)) : 1.0;
    if (m_evaluation.states == EvaluationStates::TargetVisits)
        w *= m_targetVisits(s);
    return w;
}

double ExactEvaluator::targetMeanEntropy(const std::vector<int>& states) const
{
    const bool visits = m_evaluation.states == EvaluationStates::TargetVisits;
    double sum = 0.0, mass = 0.0;
    for (int s : states) {
        const double m = visits ? m_targetVisits(s) : 1.0;
        sum += m * m_targetEntropy(s);
        mass += m;
    }
    return mass > 0.0 ? sum / mass : 0.0;
}

double ExactEvaluator::weightedKl(const Eigen::MatrixXd& logPolicy,
                                  const std::vector<int>& states) const
{
    return weightedKl(policyRows(logPolicy, m_learner.kernels), states);
}

double ExactEvaluator::weightedKl(const PolicyRows& rows, const std::vector<int>& states) const
{
    // Every state's KL a column at a time (categoricalKl's sum, vectorised), then the
    // evaluation states' weighted mean.
    Eigen::ArrayXd kl = Eigen::ArrayXd::Zero(rows.floored.rows());
    const bool candidateFirst = m_evaluation.kl == KlDirection::CandidateTarget;
    for (Eigen::Index a = 0; a < rows.floored.cols(); ++a) {
        const auto difference = rows.floored.col(a) - m_targetFloored.col(a);
        if (candidateFirst)
            kl += rows.probability.col(a).array() * difference;
        else
            kl -= m_targetProbability.col(a).array() * difference;
    }
    double weightSum = 0.0, weighted = 0.0;
    for (int s : states) {
        const double w = baseWeight(s);
        weightSum += w;
        weighted += w * std::max(kl(s), 0.0);
    }
    return weightSum > 0.0 ? weighted / weightSum : 0.0;
}

double ExactEvaluator::candidateMeanEntropy(const Eigen::MatrixXd& logPolicy,
                                            const std::vector<int>& states) const
{
    return candidateMeanEntropy(policyRows(logPolicy, m_learner.kernels), states);
}

double ExactEvaluator::candidateMeanEntropy(const PolicyRows& rows,
                                            const std::vector<int>& states) const
{
    const bool visits = m_evaluation.states == EvaluationStates::TargetVisits;
    const double hMax = std::log(static_cast<double>(m_product->actionCount()));
    const Eigen::ArrayXd entropy =
        -(rows.probability.array() * rows.floored).rowwise().sum() / hMax;
    double sum = 0.0, mass = 0.0;
    for (int s : states) {
        const double m = visits ? m_targetVisits(s) : 1.0;
        sum += m * entropy(s);
        mass += m;
    }
    return mass > 0.0 ? sum / mass : 0.0;
}

std::vector<int> ExactEvaluator::evaluationStates(const logic::Explanation& e) const
{
    const int S = m_product->stateCount();
    const int n = m_product->predicateCount();
    std::vector<int> states;
    states.reserve(static_cast<size_t>(S));
    for (int s = 0; s < S; ++s) {
        const std::span<const double> rho(m_product->robustnessRow(s), static_cast<size_t>(n));
        bool keep = true;
        if (m_evaluation.states == EvaluationStates::TargetVisits) {
            if (m_targetVisits(s) > 0.0)
                states.push_back(s);
            continue;
        }
        if (m_evaluation.states != EvaluationStates::All)
            keep = logic::partRobustness(e, logic::Part::G, rho) > 0.0;
        if (keep && m_evaluation.states == EvaluationStates::BothNonTrap)
            keep = logic::partRobustness(*m_targetSpec, logic::Part::G, rho) > 0.0;
        if (keep)
            states.push_back(s);
    }
    return states;
}

ExactEvaluator::Solved ExactEvaluator::solveCandidate(const logic::Explanation& e,
                                                      const std::vector<int>& states,
                                                      learn::ArrivalLabels labels,
                                                      const Eigen::VectorXd* warm,
                                                      std::stop_token stop) const
{
    Solved out;
    out.labels = std::move(labels);
    if (m_learnerConfig.type != "soft-vi") {
        // The paper's pipeline: N_rep RL replicates, keep the one with the highest entropy (or
        // the highest expected return, or the lowest wKL: learner.keep_replicate).
        const int replicates = m_learnerConfig.type == "ppo" ? m_learnerConfig.ppo.replicates
                                                             : m_learnerConfig.sac.replicates;
        const bool byReturn =
            m_learnerConfig.keepReplicate == LearnerConfig::KeepReplicate::BestReturn;
        const bool byUtility =
            m_learnerConfig.keepReplicate == LearnerConfig::KeepReplicate::BestUtility;
        const std::string key = logic::toReference(e, m_names);
        double best = -std::numeric_limits<double>::infinity();
        for (int rep = 0; rep < replicates; ++rep) {
            const auto seed = m_learnerConfig.candidateSeed(key, std::to_string(rep));
            auto trained = m_trainRl(e, m_learnerConfig, m_reward, seed, stop);
            const double wkl =
                replicates > 1 || byUtility ? weightedKl(trained.logPolicy, states) : 0.0;
            const double entropy = candidateMeanEntropy(trained.logPolicy, states);
            if (replicates > 1) {
                out.replicateWkl.push_back(wkl);
                out.replicateEntropy.push_back(entropy);
            }
            const double score =
                byReturn    ? m_product->episodeStats(out.labels, trained.logPolicy).expectedReturn
                : byUtility ? -wkl
                            : entropy;
            out.iterations += trained.stats.updates;
            if (score > best) {
                best = score;
                out.keptReplicate = rep;
                out.logPolicy = std::move(trained.logPolicy);
                out.rlStats = std::move(trained.stats);
            }
        }
        return out;
    }
    if (!m_learnerConfig.calibrateTemperature) {
        auto solution = m_product->solve(out.labels, m_learner, stop, warm);
        out.logPolicy = std::move(solution.logPolicy);
        out.iterations = solution.stats.iterations;
        out.converged = solution.stats.converged;
        out.residuals = std::move(solution.stats.residuals);
        out.temperature = m_learner.temperature;
        out.values = std::move(solution.values);
        return out;
    }
    // Temperature calibration: the candidate's mean normalised entropy on the evaluation states
    // should match the target's. Entropy grows with the temperature, so bracket by factors of 4
    // from the configured value, then bisect in log space; each solve starts from the last values.
    const double goal = targetMeanEntropy(states);
    learn::SoftViConfig config = m_learner;
    Eigen::VectorXd values = warm ? *warm : Eigen::VectorXd();
    auto excess = [&](double tau) {
        config.temperature = tau;
        auto solution =
            m_product->solve(out.labels, config, stop, values.size() ? &values : nullptr);
        if (stop.stop_requested())
            throw Cancelled();
        out.iterations += solution.stats.iterations;
        out.converged = out.converged && solution.stats.converged;
        values = solution.values;
        const double h = candidateMeanEntropy(solution.logPolicy, states);
        out.logPolicy = std::move(solution.logPolicy);
        out.temperature = tau;
        return h - goal;
    };
    double lo = m_learner.temperature, hi = lo;
    const double first = excess(lo);
    constexpr double kMin = 1e-5, kMax = 1e3;
    if (first > 0.0) {
        while (lo > kMin && excess(lo / 4.0) > 0.0)
            lo /= 4.0;
        hi = lo;
        lo = std::max(lo / 4.0, kMin);
    } else {
        while (hi < kMax && excess(hi * 4.0) < 0.0)
            hi *= 4.0;
        lo = hi;
        hi = std::min(hi * 4.0, kMax);
    }
    for (int k = 0; k < 8; ++k) {
        const double mid = std::sqrt(lo * hi);
        (excess(mid) > 0.0 ? hi : lo) = mid;
    }
    excess(std::sqrt(lo * hi));
    out.values = std::move(values);
    return out;
}

CandidateEvaluation ExactEvaluator::evaluate(const logic::Explanation& e,
                                             std::stop_token stop) const
{
    return evaluateFrom(e, nullptr, nullptr, stop);
}

CandidateEvaluation ExactEvaluator::evaluateFrom(const logic::Explanation& e,
                                                 const SolverStatePtr& from, SolverStatePtr* solved,
                                                 std::stop_token stop) const
{
    const auto start = std::chrono::steady_clock::now();
    const logic::Explanation c = logic::canonicalize(e);
    const std::vector<int> states = evaluationStates(c);
    const auto* relative =
        m_learnerConfig.warmStart && from ? dynamic_cast<const SoftViState*>(from.get()) : nullptr;
    const Eigen::VectorXd* warm = relative ? &relative->values : nullptr;
    auto labels = m_product->label(c, m_reward, m_learner.kernels);
    const bool memo = sharesTwins();
    const Digest digest = memo ? digestOf(labels, states) : Digest{};
    if (memo) {
        std::lock_guard lock(m_twinMutex);
        if (const auto it = m_twins.find(digest); it != m_twins.end()) {
            if (solved)
                solved->reset();
            return twinCopy(
                it->second, c, m_names,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        }
    }
    Solved out = m_evaluation.score == ScoreKind::OptimalityGap
                     ? gapOfTarget(c, states, std::move(labels), warm, stop)
                     : solveCandidate(c, states, std::move(labels), warm, stop);
    if (solved) {
        solved->reset();
        if (m_learnerConfig.warmStart && out.values.size()) {
            auto state = std::make_shared<SoftViState>();
            state->values = std::move(out.values);
            *solved = std::move(state);
        }
    }
    CandidateEvaluation r = scored(c, states, out, start);
    if (memo) {
        std::lock_guard lock(m_twinMutex);
        if (m_twins.size() < kMaxTwinMemo)
            m_twins.emplace(digest, r);
    }
    return r;
}

bool ExactEvaluator::sharesTwins() const
{
    // RL candidates derive their seeds from the formula, so only soft VI has twins to copy.
    return m_learnerConfig.type == "soft-vi" && m_learnerConfig.shareTwins;
}

std::optional<std::string> ExactEvaluator::twinKey(const logic::Explanation& e) const
{
    if (!sharesTwins())
        return std::nullopt;
    const logic::Explanation c = logic::canonicalize(e);
    const Digest d =
        digestOf(m_product->label(c, m_reward, m_learner.kernels), evaluationStates(c));
    char text[40];
    std::snprintf(text, sizeof text, "%016llx%016llx", static_cast<unsigned long long>(d.a),
                  static_cast<unsigned long long>(d.b));
    return std::string(text);
}

ExactEvaluator::Digest ExactEvaluator::digestOf(const learn::ArrivalLabels& labels,
                                                const std::vector<int>& states)
{
    // Two independent multiply-rotate streams over every 64-bit word, each finished with
    // MurmurHash3's fmix64.
    Digest d{0x9e3779b97f4a7c15ULL, 0xc2b2ae3d27d4eb4fULL};
    const auto mix = [&d](std::uint64_t w) {
        d.a = std::rotl(d.a ^ (w * 0x87c37b91114253d5ULL), 31) * 0x4cf5ad432745937fULL;
        d.b = std::rotl(d.b ^ (w * 0x52dce729da3ed4c3ULL), 29) * 0x38495ab5ULL + 0x9e3779b9ULL;
    };
    for (Eigen::Index s = 0; s < labels.reward.size(); ++s)
        mix(std::bit_cast<std::uint64_t>(labels.reward(s)));
    std::uint64_t word = 0;
    for (size_t s = 0; s < labels.arrival.size(); ++s) {
        word = (word << 8) | static_cast<std::uint64_t>(labels.arrival[s]);
        if (s % 8 == 7)
            mix(std::exchange(word, 0));
    }
    mix(word);
    mix(labels.arrival.size());
    for (int s : states)
        mix(static_cast<std::uint64_t>(s));
    mix(states.size());
    const auto fmix = [](std::uint64_t k) {
        k ^= k >> 33;
        k *= 0xff51afd7ed558ccdULL;
        k ^= k >> 33;
        k *= 0xc4ceb9fe1a85ec53ULL;
        return k ^ (k >> 33);
    };
    return {fmix(d.a), fmix(d.b)};
}

std::vector<double> ExactEvaluator::normalisedWeights(const std::vector<int>& states) const
{
    std::vector<double> w;
    w.reserve(states.size());
    double sum = 0.0;
    for (int s : states) {
        w.push_back(baseWeight(s));
        sum += w.back();
    }
    for (double& x : w)
        x = sum > 0.0 ? x / sum : 0.0;
    return w;
}

ExactEvaluator::Solved ExactEvaluator::gapOfTarget(const logic::Explanation&,
                                                   const std::vector<int>& states,
                                                   learn::ArrivalLabels labels,
                                                   const Eigen::VectorXd* warm,
                                                   std::stop_token stop) const
{
    Solved out;
    out.byGap = true;
    out.labels = std::move(labels);
    const std::vector<double> weights = normalisedWeights(states);
    const OptimalityGapInputs in{.product = *m_product,
                                 .labels = out.labels,
                                 .targetLogPolicy = m_targetLogPolicy,
                                 .states = states,
                                 .weights = weights,
                                 .gamma = m_learner.gamma,
                                 .temperature = m_evaluation.gapTemperature,
                                 .startTemperature = m_learner.temperature,
                                 .solver = m_learner.solver};
    auto gap = optimalityGap(in, stop);
    out.improvedLogPolicy = std::move(gap.improvedLogPolicy);
    out.gapTemperature = gap.temperature;
    out.gap = gap.gap;
    // The return filter asks whether the formula's reward can be earned at all, which is a
    // question about its soft-optimal policy, not about the target: judged by the improved
    // target instead, a hot target's own formula (reached in 41% of its episodes) fell below the
    // threshold on a random board. On an exact model that policy is one soft value iteration,
    // and with it comes the paper's wKL.
    auto solution = m_product->solve(out.labels, m_learner, stop, warm);
    out.logPolicy = std::move(solution.logPolicy);
    out.values = std::move(solution.values);
    out.iterations = gap.sweeps + solution.stats.iterations;
    out.converged = gap.converged && solution.stats.converged;
    out.temperature = m_learner.temperature;
    return out;
}

CandidateEvaluation ExactEvaluator::scored(const logic::Explanation& c,
                                           const std::vector<int>& states, const Solved& solved,
                                           std::chrono::steady_clock::time_point start) const
{
    CandidateEvaluation r;
    r.canonical = c;
    r.key = logic::canonicalKey(r.canonical);
    r.spec = logic::toReference(r.canonical, m_names);
    r.learner = m_learnerConfig.type;
    const auto solvedAt = std::chrono::steady_clock::now();
    r.solveSeconds = std::chrono::duration<double>(solvedAt - start).count();
    r.sweeps = solved.iterations;
    r.converged = solved.converged;
    r.temperature = solved.temperature;
    r.residuals.assign(solved.residuals.begin(), solved.residuals.end());
    r.replicateWkl = solved.replicateWkl;
    r.replicateEntropy = solved.replicateEntropy;
    r.keptReplicate = solved.keptReplicate;
    for (const auto& p : solved.rlStats.curve) {
        r.curveSteps.push_back(static_cast<float>(p.steps));
        r.curveReturns.push_back(static_cast<float>(p.meanEpisodeReturn));
    }
    // The candidate's rows serve its episodes, its KL and its entropy; with fidelity, the target
    // and a uniform policy share the candidate's propagation.
    const PolicyRows rows = policyRows(solved.logPolicy, m_learner.kernels);
    std::vector<const Eigen::MatrixXd*> policies{&rows.probability};
    if (m_evaluation.fidelity) {
        policies.push_back(&m_targetProbability);
        policies.push_back(&m_uniformProbability);
    }
    const auto episodes = m_product->episodeStatsOf(solved.labels, policies);
    const auto& episode = episodes.front();
    r.expectedReturn = episode.expectedReturn;
    r.goalProbability = episode.goalProbability;
    r.trapProbability = episode.trapProbability;
    r.meanLength = episode.meanLength;
    r.passedFilter = r.expectedReturn > m_evaluation.returnThreshold;
    if (m_evaluation.fidelity) {
        r.targetSatisfaction = episodes[1].goalProbability;
        r.uniformSatisfaction = episodes[2].goalProbability;
    }
    const auto returnAt = std::chrono::steady_clock::now();
    r.returnSeconds = std::chrono::duration<double>(returnAt - solvedAt).count();

    r.evaluatedStates = static_cast<int>(states.size());
    r.passedFilter = r.passedFilter && !states.empty();
    r.wkl = states.empty() ? kNoStatesWkl : weightedKl(rows, states);
    if (solved.byGap) {
        r.rankedByGap = true;
        r.gap = states.empty() ? kNoStatesWkl : solved.gap;
        r.gapTemperature = solved.gapTemperature;
        r.learner = "soft-vi"; // what the return filter's policy came from
    }
    r.utility = -r.rankedScore();
    // The plain mean over the evaluation states, whatever their weights.
    const double hMax = std::log(static_cast<double>(m_product->actionCount()));
    const Eigen::ArrayXd stateEntropy =
        -(rows.probability.array() * rows.floored).rowwise().sum() / hMax;
    double entropy = 0.0;
    for (int s : states)
        entropy += stateEntropy(s);
    r.entropy = states.empty() ? 0.0 : entropy / static_cast<double>(states.size());
    const auto end = std::chrono::steady_clock::now();
    r.klSeconds = std::chrono::duration<double>(end - returnAt).count();
    r.seconds = std::chrono::duration<double>(end - start).count();
    return r;
}

StateBreakdown ExactEvaluator::breakdown(const logic::Explanation& e, std::stop_token stop) const
{
    const auto start = std::chrono::steady_clock::now();
    const logic::Explanation c = logic::canonicalize(e);
    const std::vector<int> states = evaluationStates(c);
    const bool byGap = m_evaluation.score == ScoreKind::OptimalityGap;
    auto labels = m_product->label(c, m_reward, m_learner.kernels);
    const Solved solved = byGap ? gapOfTarget(c, states, std::move(labels), nullptr, stop)
                                : solveCandidate(c, states, std::move(labels), nullptr, stop);
    StateBreakdown out;
    // The solve is the expensive part; the score from it comes almost free.
    out.evaluation = scored(c, states, solved, start);
    out.states = states;
    // Under the gap, the terms behind it: the target against its improved policy.
    const auto& lc = byGap ? solved.improvedLogPolicy : solved.logPolicy;
    double weightSum = 0.0;
    for (int s : out.states) {
        const double w = baseWeight(s);
        out.weight.push_back(w);
        weightSum += w;
        // Under the gap, the per-state terms are KL(target || improved target).
        out.kl.push_back(m_evaluation.kl == KlDirection::CandidateTarget && !byGap
                             ? categoricalKl(lc, m_targetLogPolicy, s)
                             : categoricalKl(m_targetLogPolicy, lc, s));
        std::vector<double> pt, pc;
        for (int a = 0; a < m_product->actionCount(); ++a) {
            pt.push_back(std::exp(m_targetLogPolicy(s, a)));
            pc.push_back(std::exp(lc(s, a)));
        }
        out.targetProbabilities.push_back(std::move(pt));
        out.candidateProbabilities.push_back(std::move(pc));
    }
    for (size_t k = 0; k < out.states.size(); ++k) {
        out.weight[k] = weightSum > 0.0 ? out.weight[k] / weightSum : 0.0;
        out.contribution.push_back(out.weight[k] * out.kl[k]);
    }
    return out;
}

bool isUniformPolicy(const Eigen::MatrixXd& logPolicy)
{
    if (logPolicy.rows() == 0 || logPolicy.cols() == 0)
        return false;
    const double uniform = -std::log(static_cast<double>(logPolicy.cols()));
    Eigen::Index count = 0;
    for (Eigen::Index s = 0; s < logPolicy.rows(); ++s)
        count += (logPolicy.row(s).array() - uniform).abs().maxCoeff() < 1e-4 ? 1 : 0;
    // "Nearly": log-probabilities within 1e-4 of uniform (a soft-VI target at a huge
    // temperature) rank candidates by noise; and a handful of states where a table policy was
    // left untrained should not hide the warning.
    return static_cast<double>(count) >= 0.99 * static_cast<double>(logPolicy.rows());
}

} // namespace ltlens::search
