#pragma once

// What the rollout evaluator's sources share: timing, Gaussian entropies, matrix rows and the
// guard that turns a plugin's exception into one line.

#include "experiment/experiment.h"
#include "policy/policy_file.h"
#include "rollout_evaluator.h"
#include "sampled_evaluator.h"
#include "util/errors.h"

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace ltlens::search::rollout {

inline double secondsSince(std::chrono::steady_clock::time_point t)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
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

// A plugin's own exception (anything but bad input or a stop), and a Python environment's, becomes
// one line naming the plugin file and what ltlens was doing, so that a user finds which code and
// which candidate broke. A built-in's exception stays what it is: an internal error.
template <class F>
auto guarded(const EnvironmentConfig& environment, const std::string& doing, F&& work)
    -> decltype(work())
{
    try {
        return work();
    } catch (const UserCodeError& e) {
        // A Python environment's exception: the same line, its traceback kept.
        throw UserCodeError(environment.plugin.string() + ": environment " + environment.name() +
                                " failed " + doing + ": " + e.what(),
                            e.details());
    } catch (const InputError&) {
        throw;
    } catch (const Cancelled&) {
        throw;
    } catch (const std::exception& e) {
        if (environment.plugin.empty())
            throw;
        throw InputError(environment.plugin.string() + ": environment " + environment.name() +
                         " failed " + doing + ": " + e.what());
    }
}

// The return filter's figures from episode statistics (rolled out, or read off recorded
// episodes), and the filter's verdict.
template <class EpisodeFigures>
void setEpisodeFigures(CandidateEvaluation& r, const EpisodeFigures& episodes, double threshold)
{
    r.expectedReturn = episodes.meanReturn;
    r.goalProbability = episodes.goalProbability;
    r.trapProbability = episodes.trapProbability;
    r.meanLength = episodes.meanLength;
    r.passedFilter = r.expectedReturn > threshold;
}

} // namespace ltlens::search::rollout

namespace ltlens::search {

// A policy's action distributions on the sample: Gaussians (box) or log-probabilities.
struct RolloutEvaluator::Distributions {
    policy::GaussianBatch gaussian;
    Eigen::MatrixXd logProbs;
};

struct RolloutEvaluator::Scored {
    CandidateEvaluation evaluation;
    std::vector<int> states;
    std::vector<double> weight;
    std::vector<double> kl;
    Distributions candidate;
};

} // namespace ltlens::search
