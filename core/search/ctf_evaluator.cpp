#include "ctf_evaluator.h"

#include "logic/formula.h"
#include "logic/printers.h"
#include "util/errors.h"

#include <chrono>
#include <cmath>

namespace ltlens::search {

namespace {

constexpr double kLogFloor = -700.0; // log-probabilities below this count as this (exp underflows)

double entropyOfRow(const Eigen::MatrixXd& logPolicy, Eigen::Index s)
{
    double h = 0.0;
    for (Eigen::Index a = 0; a < logPolicy.cols(); ++a) {
        const double lp = std::max(logPolicy(s, a), kLogFloor);
        h -= std::exp(lp) * lp;
    }
    return h;
}

double klOfRows(const Eigen::MatrixXd& lp, const Eigen::MatrixXd& lq, Eigen::Index s)
{
    // D(p || q) = sum_a p_a (log p_a - log q_a), in log space so tiny probabilities stay exact.
    double kl = 0.0;
    for (Eigen::Index a = 0; a < lp.cols(); ++a) {
        const double x = std::max(lp(s, a), kLogFloor);
        const double y = std::max(lq(s, a), kLogFloor);
        kl += std::exp(x) * (x - y);
    }
    return std::max(kl, 0.0);
}

} // namespace

learn::SoftViConfig softViConfig(const LearnerConfig& config)
{
    learn::SoftViConfig c;
    c.gamma = config.gamma;
    c.temperature = config.temperature;
    c.solver.tolerance = config.tolerance;
    c.solver.maxIterations = config.maxSweeps;
    c.solver.andersonMemory = config.andersonMemory;
    return c;
}

Eigen::MatrixXd trainTabularPolicy(const learn::CtfProduct& product, const logic::Explanation& spec,
                                   const LearnerConfig& learner,
                                   const automaton::RewardConfig& reward,
                                   learn::FixedPointStats* stats)
{
    const auto labels = product.label(spec, reward);
    auto solution = product.solve(labels, softViConfig(learner));
    if (stats)
        *stats = solution.stats;
    return std::move(solution.logPolicy);
}

struct CtfEvaluator::Solved {
    learn::SoftViSolution solution;
    learn::ArrivalLabels labels;
};

CtfEvaluator::CtfEvaluator(const Experiment& experiment,
                           std::shared_ptr<const learn::CtfProduct> product,
                           Eigen::MatrixXd targetLogPolicy,
                           std::optional<logic::Explanation> targetSpec)
    : m_evaluation(experiment.evaluation)
    , m_learner(softViConfig(experiment.learner))
    , m_reward(experiment.reward)
    , m_product(std::move(product))
    , m_targetLogPolicy(std::move(targetLogPolicy))
    , m_targetSpec(std::move(targetSpec))
    , m_names(experiment.predicates.names())
{
    if (m_targetLogPolicy.rows() != m_product->stateCount() ||
        m_targetLogPolicy.cols() != env::ctf::kActionCount)
        throw InputError("target policy: expected action distributions for " +
                         std::to_string(m_product->stateCount()) + " states x 5 actions");
    if (m_targetLogPolicy.array().isNaN().any())
        throw InputError("target policy: its action distributions contain NaN");
    if (m_evaluation.states == EvaluationStates::BothNonTrap && !m_targetSpec)
        throw InputError("evaluation.states = both-non-trap needs the target's spec (target.spec)");
    const double hMax = std::log(static_cast<double>(env::ctf::kActionCount));
    m_targetEntropy.resize(m_targetLogPolicy.rows());
    for (Eigen::Index s = 0; s < m_targetLogPolicy.rows(); ++s)
        m_targetEntropy(s) = entropyOfRow(m_targetLogPolicy, s) / hMax;
}

std::vector<int> CtfEvaluator::evaluationStates(const logic::Explanation& e) const
{
    const int S = m_product->stateCount();
    const int n = m_product->predicateCount();
    std::vector<int> states;
    states.reserve(static_cast<size_t>(S));
    for (int s = 0; s < S; ++s) {
        const std::span<const double> rho(m_product->robustnessRow(s), static_cast<size_t>(n));
        bool keep = true;
        if (m_evaluation.states != EvaluationStates::All)
            keep = logic::partRobustness(e, logic::Part::G, rho) > 0.0;
        if (keep && m_evaluation.states == EvaluationStates::BothNonTrap)
            keep = logic::partRobustness(*m_targetSpec, logic::Part::G, rho) > 0.0;
        if (keep)
            states.push_back(s);
    }
    return states;
}

CtfEvaluator::Solved CtfEvaluator::solveCandidate(const logic::Explanation& e,
                                                  std::stop_token stop) const
{
    Solved out;
    out.labels = m_product->label(e, m_reward);
    out.solution = m_product->solve(out.labels, m_learner, stop);
    return out;
}

CandidateEvaluation CtfEvaluator::evaluate(const logic::Explanation& e, std::stop_token stop) const
{
    const auto start = std::chrono::steady_clock::now();
    CandidateEvaluation r;
    r.canonical = logic::canonicalize(e);
    r.key = logic::canonicalKey(r.canonical);
    r.spec = logic::toReference(r.canonical, m_names);
    r.learner = "soft-vi";
    const Solved solved = solveCandidate(r.canonical, stop);
    const auto solvedAt = std::chrono::steady_clock::now();
    r.solveSeconds = std::chrono::duration<double>(solvedAt - start).count();
    r.sweeps = solved.solution.stats.iterations;
    r.converged = solved.solution.stats.converged;
    r.residuals.assign(solved.solution.stats.residuals.begin(),
                       solved.solution.stats.residuals.end());
    const auto episode = m_product->episodeStats(solved.labels, solved.solution.logPolicy);
    r.expectedReturn = episode.expectedReturn;
    r.goalProbability = episode.goalProbability;
    r.trapProbability = episode.trapProbability;
    r.meanLength = episode.meanLength;
    r.passedFilter = r.expectedReturn > m_evaluation.returnThreshold;
    const auto returnAt = std::chrono::steady_clock::now();
    r.returnSeconds = std::chrono::duration<double>(returnAt - solvedAt).count();

    const std::vector<int> states = evaluationStates(r.canonical);
    const auto& lc = solved.solution.logPolicy;
    const double hMax = std::log(static_cast<double>(env::ctf::kActionCount));
    double weightSum = 0.0, weighted = 0.0, entropy = 0.0;
    for (int s : states) {
        const double w = m_evaluation.weighted ? std::max(0.0, 1.0 - m_targetEntropy(s)) : 1.0;
        const double kl = m_evaluation.kl == KlDirection::CandidateTarget
                              ? klOfRows(lc, m_targetLogPolicy, s)
                              : klOfRows(m_targetLogPolicy, lc, s);
        weightSum += w;
        weighted += w * kl;
        entropy += entropyOfRow(lc, s) / hMax;
    }
    r.evaluatedStates = static_cast<int>(states.size());
    r.wkl = weightSum > 0.0 ? weighted / weightSum : 0.0;
    r.utility = -r.wkl;
    r.entropy = states.empty() ? 0.0 : entropy / static_cast<double>(states.size());
    const auto end = std::chrono::steady_clock::now();
    r.klSeconds = std::chrono::duration<double>(end - returnAt).count();
    r.seconds = std::chrono::duration<double>(end - start).count();
    return r;
}

StateBreakdown CtfEvaluator::breakdown(const logic::Explanation& e, std::stop_token stop) const
{
    const logic::Explanation c = logic::canonicalize(e);
    const Solved solved = solveCandidate(c, stop);
    StateBreakdown out;
    out.states = evaluationStates(c);
    const auto& lc = solved.solution.logPolicy;
    double weightSum = 0.0;
    for (int s : out.states) {
        const double w = m_evaluation.weighted ? std::max(0.0, 1.0 - m_targetEntropy(s)) : 1.0;
        out.weight.push_back(w);
        weightSum += w;
        out.kl.push_back(m_evaluation.kl == KlDirection::CandidateTarget
                             ? klOfRows(lc, m_targetLogPolicy, s)
                             : klOfRows(m_targetLogPolicy, lc, s));
        std::vector<double> pt, pc;
        for (int a = 0; a < env::ctf::kActionCount; ++a) {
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

} // namespace ltlens::search
