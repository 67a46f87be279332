#include "branch_rollouts.h"

#include "automaton/fspa.h"
#include "categorical.h"
#include "exec/seeding.h"
#include "rollout_evaluator.h"
#include "util/errors.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

namespace ltlens::search {

namespace {

constexpr int kSlots = 64; // branches stepped side by side, one forward for all

double logNormal(double x, double mean, double logStd)
{
    const double z = (x - mean) * std::exp(-logStd);
    return -0.5 * z * z - logStd - 0.5 * std::log(2.0 * std::numbers::pi);
}

// KL(N(mean, sigma^2) || N(0, kGapReferenceStd^2)), summed over the dimensions.
double klToReference(const policy::GaussianBatch& g, Eigen::Index row)
{
    const double s0 = kGapReferenceStd;
    double kl = 0.0;
    for (Eigen::Index d = 0; d < g.mean.cols(); ++d) {
        const double logStd = g.logStd(row, d), mean = g.mean(row, d);
        kl +=
            std::log(s0) - logStd + (std::exp(2.0 * logStd) + mean * mean) / (2.0 * s0 * s0) - 0.5;
    }
    return kl;
}

double klToUniform(const Eigen::MatrixXd& logProbs, Eigen::Index row)
{
    return std::log(static_cast<double>(logProbs.cols())) - entropyOfRow(logProbs, row);
}

std::uint64_t streamSeed(std::uint64_t seed, std::uint64_t stream, std::int64_t index)
{
    return exec::mix64(
        seed ^ exec::mix64(stream * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(index) + 1));
}

// Every action is an atom: the reference is the uniform policy, the target's weights its own
// probabilities.
void discreteAtoms(BranchRecording& out, const Eigen::MatrixXd& logProbs)
{
    const Eigen::Index rows = static_cast<Eigen::Index>(out.replicates) * out.states;
    const Eigen::Index A = logProbs.cols();
    out.logBase.setConstant(rows, A, -std::log(static_cast<double>(A)));
    out.targetWeight.resize(rows, A);
    out.targetToReference.resize(rows);
    for (Eigen::Index r = 0; r < rows; ++r) {
        const Eigen::Index i = r % out.states;
        for (Eigen::Index a = 0; a < A; ++a)
            out.targetWeight(r, a) = std::exp(std::max(logProbs(i, a), kLogFloor));
        out.targetWeight.row(r) /= out.targetWeight.row(r).sum();
        out.targetToReference(r) = klToUniform(logProbs, i);
    }
}

// Atoms drawn from the mixture rho = (target + reference) / 2, so that both the target's own
// actions and the rest of the box are covered; importance weights reference / rho (for the
// normaliser, bounded by 2) and target / rho (self-normalised, for the target's expectations).
void boxAtoms(BranchRecording& out, const policy::GaussianBatch& g, std::uint64_t seed)
{
    const Eigen::Index rows = static_cast<Eigen::Index>(out.replicates) * out.states;
    const int K = out.atoms, D = out.actionDim;
    out.logBase.resize(rows, K);
    out.targetWeight.resize(rows, K);
    out.targetToReference.resize(rows);
    out.atomActions.resize(rows * K, D);
    const double logHalf = std::log(0.5), logK = std::log(static_cast<double>(K));
    for (Eigen::Index r = 0; r < rows; ++r) {
        const Eigen::Index i = r % out.states;
        std::mt19937_64 rng(streamSeed(seed, 1, r));
        std::normal_distribution<double> normal;
        std::bernoulli_distribution fromTarget(0.5);
        for (int k = 0; k < K; ++k) {
            const bool target = fromTarget(rng);
            double logTarget = 0.0, logReference = 0.0;
            for (int d = 0; d < D; ++d) {
                const double mean = target ? g.mean(i, d) : 0.0;
                const double std = target ? std::exp(g.logStd(i, d)) : kGapReferenceStd;
                const double x = mean + std * normal(rng);
                out.atomActions(r * K + k, d) = x;
                logTarget += logNormal(x, g.mean(i, d), g.logStd(i, d));
                logReference += logNormal(x, 0.0, std::log(kGapReferenceStd));
            }
            const double hi = std::max(logTarget, logReference);
            const double logRho =
                logHalf + hi + std::log(std::exp(logTarget - hi) + std::exp(logReference - hi));
            out.logBase(r, k) = logReference - logRho - logK;
            out.targetWeight(r, k) = logTarget - logRho;
        }
        const double top = out.targetWeight.row(r).maxCoeff();
        out.targetWeight.row(r) = (out.targetWeight.row(r) - top).exp();
        out.targetWeight.row(r) /= out.targetWeight.row(r).sum();
        out.targetToReference(r) = klToReference(g, i);
    }
}

struct Slot {
    std::int64_t branch = -1;
    bool first = true;
    std::unique_ptr<learn::ProductEnv> env;
    std::mt19937_64 rng;
    std::vector<double> features, regulariser;
};

// Writes the target's stochastic action at observation row k, and what it pays there.
double sampleAction(const policy::TorchScriptPolicy& target, bool discrete,
                    const policy::GaussianBatch& g, const Eigen::MatrixXd& logProbs, int k,
                    std::mt19937_64& rng, std::span<float> action)
{
    if (discrete) {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        double x = u(rng), cumulative = 0.0;
        Eigen::Index a = 0;
        for (; a + 1 < logProbs.cols(); ++a) {
            cumulative += std::exp(logProbs(k, a));
            if (x < cumulative)
                break;
        }
        action[0] = static_cast<float>(a);
        return klToUniform(logProbs, k);
    }
    std::normal_distribution<double> normal;
    for (Eigen::Index d = 0; d < g.mean.cols(); ++d) {
        const double x = g.mean(k, d) + std::exp(g.logStd(k, d)) * normal(rng);
        action[static_cast<size_t>(d)] =
            static_cast<float>(target.info().squash ? std::tanh(x) : x);
    }
    return klToReference(g, k);
}

} // namespace

void requireActionDensity(const policy::GaussianBatch& target, const std::string& file)
{
    for (Eigen::Index r = 0; r < target.logStd.rows(); ++r)
        for (Eigen::Index d = 0; d < target.logStd.cols(); ++d) {
            const double v = target.logStd(r, d);
            if (std::isfinite(v) && v >= kMinGapLogStd)
                continue;
            throw InputError(file +
                             ": evaluation.score = optimality-gap needs the target's action "
                             "probabilities, and its log-std is " +
                             std::to_string(v) + " (a deterministic policy; use wkl)");
        }
}

BranchRecording recordBranches(const policy::TorchScriptPolicy& target,
                               const learn::ProductTask& continuation, const SampledStates& sample,
                               const std::vector<int>& states, const BranchSettings& settings,
                               std::stop_token stop)
{
    const learn::ActionSpace space = continuation.actionSpace();
    const bool discrete = space.discrete();
    BranchRecording out;
    out.states = static_cast<int>(states.size());
    out.replicates = settings.replicates;
    out.atoms = discrete ? space.size : settings.boxActions;
    out.rollouts = settings.rollouts;
    out.actionDim = discrete ? 1 : space.size;
    out.featureCount = continuation.featureCount();
    out.sampleIndex = states;
    const int obsDim = continuation.obsDim();
    policy::ObservationBatch startObs(out.states, obsDim);
    for (int i = 0; i < out.states; ++i)
        startObs.row(i) = sample.observations.row(states[static_cast<size_t>(i)]);
    if (discrete)
        discreteAtoms(out, target.logProbabilities(startObs));
    else {
        const policy::GaussianBatch g = target.gaussian(startObs);
        requireActionDensity(g, target.info().file);
        boxAtoms(out, g, settings.seed);
    }

    const std::int64_t total =
        static_cast<std::int64_t>(out.replicates) * out.states * out.atoms * out.rollouts;
    std::vector<std::vector<double>> rows(static_cast<size_t>(total));
    std::vector<std::vector<double>> paid(static_cast<size_t>(total));
    out.envEnded.assign(static_cast<size_t>(total), 0);
    std::vector<Slot> slots(kSlots);
    for (Slot& s : slots)
        s.env = std::make_unique<learn::ProductEnv>(continuation);
    policy::ObservationBatch obs(kSlots, obsDim);
    obs.setZero();
    std::vector<float> action(static_cast<size_t>(out.actionDim));
    std::int64_t next = 0;
    int active = 0;
    policy::GaussianBatch g;
    Eigen::MatrixXd logProbs;
    const auto startBranch = [&](Slot& s, int k) {
        s.branch = next++;
        s.first = true;
        // Common random numbers: the m-th branch of every atom at a state draws the same stream,
        // so that the atoms' Q-values differ by their actions more than by their luck (the gap
        // depends on those differences only).
        const std::int64_t atomRow = s.branch / out.rollouts / out.atoms;
        s.rng.seed(streamSeed(settings.seed, 2, atomRow * out.rollouts + s.branch % out.rollouts));
        s.features.clear();
        s.regulariser.clear();
        const int i = static_cast<int>((s.branch / out.rollouts / out.atoms) % out.states);
        const auto& state = sample.states[static_cast<size_t>(states[static_cast<size_t>(i)])];
        s.env->setState(state, automaton::Fspa::kPending,
                        std::span<float>(obs.row(k).data(), static_cast<size_t>(obsDim)));
        ++active;
    };
    for (int k = 0; k < kSlots && next < total; ++k)
        startBranch(slots[static_cast<size_t>(k)], k);
    while (active > 0) {
        if (stop.stop_requested())
            throw Cancelled();
        if (discrete)
            logProbs = target.logProbabilities(obs);
        else
            g = target.gaussian(obs);
        for (int k = 0; k < kSlots; ++k) {
            Slot& s = slots[static_cast<size_t>(k)];
            if (s.branch < 0)
                continue;
            if (s.first) {
                const Eigen::Index atom = (s.branch / out.rollouts) % out.atoms;
                const Eigen::Index row = s.branch / out.rollouts / out.atoms;
                if (discrete) {
                    action[0] = static_cast<float>(atom);
                } else {
                    for (int d = 0; d < out.actionDim; ++d) {
                        const double x = out.atomActions(row * out.atoms + atom, d);
                        action[static_cast<size_t>(d)] =
                            static_cast<float>(target.info().squash ? std::tanh(x) : x);
                    }
                }
                s.first = false;
            } else {
                s.regulariser.back() =
                    sampleAction(target, discrete, g, logProbs, k, s.rng, action);
            }
            const auto obsRow = std::span<float>(obs.row(k).data(), static_cast<size_t>(obsDim));
            const auto step = s.env->step(action, s.rng, obsRow);
            const auto f = s.env->features();
            s.features.insert(s.features.end(), f.begin(), f.end());
            s.regulariser.push_back(0.0);
            if (step.terminated || step.truncated) {
                const auto b = static_cast<size_t>(s.branch);
                out.envEnded[b] = s.env->lastStep().ended ? 1 : 0;
                rows[b] = std::move(s.features);
                paid[b] = std::move(s.regulariser);
                s.features = {};
                s.regulariser = {};
                s.branch = -1;
                --active;
                if (next < total)
                    startBranch(s, k);
            }
        }
    }
    out.rowStart.reserve(static_cast<size_t>(total) + 1);
    out.rowStart.push_back(0);
    for (std::int64_t b = 0; b < total; ++b) {
        const auto& r = rows[static_cast<size_t>(b)];
        out.features.insert(out.features.end(), r.begin(), r.end());
        out.regulariser.insert(out.regulariser.end(), paid[static_cast<size_t>(b)].begin(),
                               paid[static_cast<size_t>(b)].end());
        out.rowStart.push_back(static_cast<std::int64_t>(out.regulariser.size()));
    }
    return out;
}

BranchReturns branchReturns(const BranchRecording& recording, const learn::ProductTask& candidate,
                            double gamma)
{
    BranchReturns out;
    out.reward.assign(static_cast<size_t>(recording.branchCount()), 0.0);
    out.regulariser.assign(static_cast<size_t>(recording.branchCount()), 0.0);
    const auto F = static_cast<size_t>(recording.featureCount);
    for (std::int64_t b = 0; b < recording.branchCount(); ++b) {
        const std::int64_t first = recording.rowStart[static_cast<size_t>(b)];
        const std::int64_t last = recording.rowStart[static_cast<size_t>(b) + 1];
        int q = automaton::Fspa::kPending;
        double discount = 1.0, reward = 0.0, regulariser = 0.0;
        for (std::int64_t t = first; t < last; ++t) {
            const bool final = t + 1 == last;
            const auto features =
                std::span<const double>(recording.features).subspan(static_cast<size_t>(t) * F, F);
            const auto step = candidate.transition(
                q, features, final && recording.envEnded[static_cast<size_t>(b)] != 0, 0.0);
            q = step.q;
            reward += discount * step.step.reward;
            discount *= gamma;
            if (step.step.terminated)
                break;
            regulariser -= discount * recording.regulariser[static_cast<size_t>(t)];
        }
        out.reward[static_cast<size_t>(b)] = reward;
        out.regulariser[static_cast<size_t>(b)] = regulariser;
    }
    return out;
}

BranchValues branchValues(const BranchRecording& recording, const BranchReturns& returns,
                          int firstRollout, int endRollout)
{
    const Eigen::Index rows = static_cast<Eigen::Index>(recording.replicates) * recording.states;
    BranchValues out;
    out.reward.setZero(rows, recording.atoms);
    out.regulariser.setZero(rows, recording.atoms);
    const double n = endRollout - firstRollout;
    for (Eigen::Index r = 0; r < rows; ++r)
        for (Eigen::Index k = 0; k < recording.atoms; ++k)
            for (int m = firstRollout; m < endRollout; ++m) {
                const auto b =
                    static_cast<size_t>((r * recording.atoms + k) * recording.rollouts + m);
                out.reward(r, k) += returns.reward[b] / n;
                out.regulariser(r, k) += returns.regulariser[b] / n;
            }
    return out;
}

} // namespace ltlens::search
