#include "recorded_episodes.h"

#include "automaton/fspa.h"
#include "rollouts.h"
#include "sampled_evaluator.h"

#include <random>

namespace ltlens::search {

namespace {

RecordedEpisodes record(ActionSource& actions, const learn::ProductTask& task, int episodes,
                        std::uint64_t seed, std::stop_token stop)
{
    std::mt19937_64 rng(seed);
    RecordedEpisodes out;
    std::vector<std::vector<double>> pending(16); // per environment: rows of its episode so far
    std::vector<bool> started(16, false);
    const auto columns = static_cast<size_t>(task.featureCount());
    const auto append = [&](int k, const learn::ProductEnv& env) {
        const auto f = env.features();
        pending[static_cast<size_t>(k)].insert(pending[static_cast<size_t>(k)].end(), f.begin(),
                                               f.end());
    };
    rollOut(
        actions, task, rng,
        [&](int k, const learn::ProductEnv& env, std::span<const float>) {
            // The state before the first action is not read by the automaton.
            if (started[static_cast<size_t>(k)])
                append(k, env);
            started[static_cast<size_t>(k)] = true;
        },
        [&](int k, const learn::ProductEnv& env, double) {
            append(k, env);
            auto& rows = pending[static_cast<size_t>(k)];
            if (out.size() < episodes) {
                const auto n = static_cast<Eigen::Index>(rows.size() / columns);
                Eigen::MatrixXd m(n, static_cast<Eigen::Index>(columns));
                for (Eigen::Index r = 0; r < n; ++r)
                    for (Eigen::Index c = 0; c < m.cols(); ++c)
                        m(r, c) = rows[static_cast<size_t>(r) * columns + static_cast<size_t>(c)];
                out.steps.push_back(std::move(m));
                out.envEnded.push_back(env.lastStep().ended ? 1 : 0);
            }
            rows.clear();
            started[static_cast<size_t>(k)] = false;
        },
        [&] { return out.size() >= episodes; }, stop);
    return out;
}

} // namespace

RecordedEpisodes recordPolicyEpisodes(const policy::TorchScriptPolicy& policy,
                                      const learn::ProductTask& task, int episodes,
                                      std::uint64_t seed, std::stop_token stop)
{
    PolicyActions actions(policy, task.actionSpace().discrete());
    return record(actions, task, episodes, seed, stop);
}

RecordedEpisodes recordUniformEpisodes(const learn::ProductTask& task, int episodes,
                                       std::uint64_t seed, std::stop_token stop)
{
    UniformActions actions(task.actionSpace());
    return record(actions, task, episodes, seed, stop);
}

double satisfactionRate(const RecordedEpisodes& recorded, const learn::ProductTask& withSpec)
{
    if (recorded.steps.empty())
        return 0.0;
    int satisfied = 0;
    std::vector<double> row;
    for (const Eigen::MatrixXd& episode : recorded.steps) {
        int q = automaton::Fspa::kPending;
        row.resize(static_cast<size_t>(episode.cols()));
        for (Eigen::Index t = 0; t < episode.rows() && q == automaton::Fspa::kPending; ++t) {
            for (Eigen::Index c = 0; c < episode.cols(); ++c)
                row[static_cast<size_t>(c)] = episode(t, c);
            const auto [rhoF, rhoG] = withSpec.partRobustness(row);
            q = automaton::Fspa::stepFromParts(q, rhoF, rhoG);
        }
        satisfied += q == automaton::Fspa::kGoal ? 1 : 0;
    }
    return static_cast<double>(satisfied) / static_cast<double>(recorded.size());
}

RecordedReturns recordedReturns(const RecordedEpisodes& recorded,
                                const learn::ProductTask& withSpec)
{
    RecordedReturns out;
    if (recorded.steps.empty())
        return out;
    std::vector<double> row;
    for (size_t e = 0; e < recorded.steps.size(); ++e) {
        const Eigen::MatrixXd& episode = recorded.steps[e];
        int q = automaton::Fspa::kPending;
        bool ended = false;
        Eigen::Index t = 0;
        row.resize(static_cast<size_t>(episode.cols()));
        while (t < episode.rows() && !ended) {
            for (Eigen::Index c = 0; c < episode.cols(); ++c)
                row[static_cast<size_t>(c)] = episode(t, c);
            const bool envEnded = t + 1 == episode.rows() && recorded.envEnded[e] != 0;
            const auto step = withSpec.transition(q, row, envEnded, 0.0);
            q = step.q;
            out.meanReturn += step.step.reward;
            ended = step.step.terminated;
            ++t;
        }
        const EpisodeEnd end = episodeEnd(q, ended && q == automaton::Fspa::kPending);
        out.goalProbability += end == EpisodeEnd::Goal ? 1.0 : 0.0;
        out.trapProbability += end == EpisodeEnd::Trap ? 1.0 : 0.0;
        out.meanLength += static_cast<double>(t);
    }
    const double n = static_cast<double>(recorded.size());
    out.meanReturn /= n;
    out.goalProbability /= n;
    out.trapProbability /= n;
    out.meanLength /= n;
    return out;
}

} // namespace ltlens::search
