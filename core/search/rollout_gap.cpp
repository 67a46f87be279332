// The optimality gap on simulators (docs/method.md, "The optimality gap on simulators"): the
// target's Q-values under each candidate come from branches recorded once per run, so a
// candidate costs an automaton run over their rows and a one-dimensional fit, no training.

#include "branch_rollouts.h"
#include "categorical.h"
#include "exec/seeding.h"
#include "gap_problem.h"
#include "rollout_support.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <random>

namespace ltlens::search {

using namespace rollout;

namespace {

// A seeded choice of `count` of the sample's states, in the sample's order.
std::vector<int> chooseStates(int sampleSize, int count, std::uint64_t seed)
{
    std::vector<int> all(static_cast<size_t>(sampleSize));
    std::iota(all.begin(), all.end(), 0);
    if (count >= sampleSize)
        return all;
    std::mt19937_64 rng(seed);
    for (int k = 0; k < count; ++k) { // a partial Fisher-Yates shuffle, the same on every library
        const auto j = k + static_cast<int>(rng() % static_cast<std::uint64_t>(sampleSize - k));
        std::swap(all[static_cast<size_t>(k)], all[static_cast<size_t>(j)]);
    }
    all.resize(static_cast<size_t>(count));
    std::sort(all.begin(), all.end());
    return all;
}

// Replicate `rep`'s improvement step on the recording's rows `rows`.
GapProblem gapProblemOf(const BranchRecording& rec, const BranchValues& q,
                        const std::vector<int>& rows, int rep, const std::vector<double>& weight)
{
    const auto n = static_cast<Eigen::Index>(rows.size());
    GapProblem p;
    p.qReward.resize(n, rec.atoms);
    p.offset.resize(n, rec.atoms);
    p.targetMeanReward.resize(n);
    p.targetMeanOffset.resize(n);
    p.constant.resize(n);
    p.weight.resize(n);
    for (Eigen::Index j = 0; j < n; ++j) {
        const Eigen::Index r =
            static_cast<Eigen::Index>(rep) * rec.states + rows[static_cast<size_t>(j)];
        p.qReward.row(j) = q.reward.row(r);
        p.offset.row(j) = q.regulariser.row(r) + rec.logBase.row(r);
        p.targetMeanReward(j) = (rec.targetWeight.row(r) * q.reward.row(r)).sum();
        p.targetMeanOffset(j) = (rec.targetWeight.row(r) * q.regulariser.row(r)).sum();
        p.constant(j) = rec.targetToReference(r);
        p.weight(j) = weight[static_cast<size_t>(j)];
    }
    return p;
}

// The improved policy of replicate `rep` at the recording's state i (row j of its problem) into
// row `row`: the atoms' probabilities (discrete), or the Gaussian with the atoms' weighted mean
// and spread (box, before clipping).
void writeImproved(const BranchRecording& rec, const Eigen::ArrayXXd& logWeights, int rep,
                   Eigen::Index j, int i, int row, bool discrete, Eigen::MatrixXd& logProbs,
                   policy::GaussianBatch& gaussian)
{
    if (discrete) {
        logProbs.row(row) = logWeights.row(j).matrix();
        return;
    }
    const Eigen::Index r = static_cast<Eigen::Index>(rep) * rec.states + i;
    const Eigen::ArrayXd p = logWeights.row(j).transpose().exp();
    for (int d = 0; d < rec.actionDim; ++d) {
        double mean = 0.0, square = 0.0;
        for (int k = 0; k < rec.atoms; ++k) {
            const double x = rec.atomActions(r * rec.atoms + k, d);
            mean += p(k) * x;
            square += p(k) * x * x;
        }
        gaussian.mean(row, d) = mean;
        gaussian.logStd(row, d) = 0.5 * std::log(std::max(square - mean * mean, 1e-12));
    }
}

} // namespace

void RolloutEvaluator::recordGapBranches(const learn::ProductTask& targetTask, std::stop_token stop)
{
    // The target continues as its fidelity episodes run: seeing its own formula's automaton
    // where the environment shows it.
    const learn::ProductTask& continuation =
        m_labels->environment().observesAutomaton() && m_targetSpec ? targetTask : *m_labels;
    const EvaluationConfig& ev = m_experiment.evaluation;
    const auto seed = m_experiment.learner.seed;
    const std::vector<int> states =
        chooseStates(sampleSize(), ev.gapStates, exec::deriveSeed(seed, "gap-states"));
    const BranchSettings settings{.boxActions = ev.gapActions,
                                  .replicates = ev.gapReplicates,
                                  .rollouts = ev.gapRollouts,
                                  .seed = exec::deriveSeed(seed, "gap-branches")};
    m_branches = guarded(m_experiment.environment, "while branching for the optimality gap", [&] {
        return std::make_shared<const BranchRecording>(
            recordBranches(*m_targetPolicy, continuation, m_sample, states, settings, stop));
    });
}

RolloutEvaluator::Scored RolloutEvaluator::scoreByGap(const logic::Explanation& e,
                                                      const learn::ProductTask& task,
                                                      std::stop_token stop) const
{
    const auto start = std::chrono::steady_clock::now();
    Scored out = prepare(e, task);
    CandidateEvaluation& r = out.evaluation;
    r.rankedByGap = true;
    r.wkl = std::numeric_limits<double>::quiet_NaN();
    r.learner = "none";
    const BranchRecording& rec = *m_branches;
    // The candidate's evaluation states among those branched from.
    std::vector<bool> evaluated(static_cast<size_t>(sampleSize()), false);
    for (int s : out.states)
        evaluated[static_cast<size_t>(s)] = true;
    std::vector<int> rows;
    for (int i = 0; i < rec.states; ++i)
        if (evaluated[static_cast<size_t>(rec.sampleIndex[static_cast<size_t>(i)])])
            rows.push_back(i);
    out.states.clear();
    if (rows.empty()) {
        r.gap = kNoStatesWkl;
        r.utility = -r.gap;
        r.passedFilter = false;
        r.seconds = secondsSince(start);
        return out;
    }
    std::vector<double> weight;
    double weightSum = 0.0;
    for (int i : rows) {
        out.states.push_back(rec.sampleIndex[static_cast<size_t>(i)]);
        weight.push_back(stateWeight(out.states.back()));
        weightSum += weight.back();
    }
    for (double& w : weight) // all zero (a target at maximal entropy everywhere): equal weights
        w = weightSum > 0.0 ? w / weightSum : 1.0 / static_cast<double>(weight.size());

    const BranchReturns returns = branchReturns(rec, task, m_experiment.learner.gamma);
    const BranchValues q = branchValues(rec, returns, 0, rec.rollouts);
    // Noise in the Q-values inflates the gap (the normaliser is convex in them), by about
    // 1 / rollouts. The split-half (jackknife) correction 2 gap(all) - mean(gap(half)) removes
    // that first-order bias.
    const int half = rec.rollouts / 2;
    std::optional<BranchValues> firstHalf, secondHalf;
    if (half > 0) {
        firstHalf = branchValues(rec, returns, 0, half);
        secondHalf = branchValues(rec, returns, half, 2 * half);
    }
    const double fixedTemperature = m_experiment.evaluation.gapTemperature;
    const double startBeta = 1.0 / m_experiment.learner.temperature;
    const auto solve = [&](const BranchValues& values, int rep, double* beta) {
        const GapProblem p = gapProblemOf(rec, values, rows, rep, weight);
        *beta = fixedTemperature > 0.0 ? 1.0 / fixedTemperature : fittedGapBeta(p, startBeta, stop);
        return std::pair{p, Eigen::ArrayXd(gapTerms(p, *beta))};
    };
    out.candidate.logProbs = m_targetLogProbs;
    out.candidate.gaussian = m_targetGaussian;
    const auto R = static_cast<size_t>(rec.replicates);
    std::vector<double> gaps(R), logTemperatures(R), entropies(R);
    std::vector<Eigen::ArrayXd> repTerms(R);
    // Last to first, so that the states view is left with the first replicate's improved policy.
    for (int rep = rec.replicates - 1; rep >= 0; --rep) {
        const auto k = static_cast<size_t>(rep);
        double beta = 0.0;
        auto [p, terms] = solve(q, rep, &beta);
        if (half > 0) {
            double b1 = 0.0, b2 = 0.0;
            terms = 2.0 * terms - 0.5 * (solve(*firstHalf, rep, &b1).second +
                                         solve(*secondHalf, rep, &b2).second);
        }
        gaps[k] = (p.weight * terms).sum();
        repTerms[k] = terms;
        logTemperatures[k] = -std::log(beta);
        // The improved policy, for its entropy and the states view.
        const Eigen::ArrayXXd logWeights = improvedLogWeights(p, beta);
        double entropy = 0.0;
        for (size_t j = 0; j < rows.size(); ++j) {
            const int s = out.states[j];
            writeImproved(rec, logWeights, rep, static_cast<Eigen::Index>(j), rows[j], s,
                          m_discrete, out.candidate.logProbs, out.candidate.gaussian);
            entropy += m_discrete ? entropyOfRow(out.candidate.logProbs, s) /
                                        std::log(static_cast<double>(rec.atoms))
                                  : meanEntropy(out.candidate.gaussian, s) / kMaxEntropy;
        }
        entropies[k] = entropy / static_cast<double>(rows.size());
    }
    Eigen::ArrayXd meanTerms = Eigen::ArrayXd::Zero(static_cast<Eigen::Index>(rows.size()));
    double sumGap = 0.0, sumLogTemperature = 0.0;
    for (size_t k = 0; k < R; ++k) {
        meanTerms += repTerms[k] / rec.replicates;
        sumGap += gaps[k];
        sumLogTemperature += logTemperatures[k];
        r.entropy += entropies[k] / rec.replicates;
        if (R > 1) {
            r.replicateWkl.push_back(gaps[k]);
            r.replicateEntropy.push_back(entropies[k]);
        }
    }
    r.gap = sumGap / rec.replicates;
    r.gapTemperature = std::exp(sumLogTemperature / rec.replicates);
    r.utility = -r.gap;
    r.evaluatedStates = static_cast<int>(rows.size());
    out.weight = weight;
    out.kl.assign(meanTerms.begin(), meanTerms.end());

    // Nothing is trained, so the filter asks whether the target, acting as it does, earns the
    // formula's reward: its recorded episodes' return on the candidate's product.
    const auto returnStart = std::chrono::steady_clock::now();
    setEpisodeFigures(r, recordedReturns(m_targetEpisodes, task),
                      m_experiment.evaluation.returnThreshold);
    r.returnSeconds = secondsSince(returnStart);
    r.seconds = secondsSince(start);
    r.klSeconds = r.seconds - r.returnSeconds;
    return out;
}

} // namespace ltlens::search
