// Exact soft value iteration behind the Learner interface (no torch), for tasks whose product
// is enumerable (RlTask::solveExactly).
#include "learner.h"
#include "util/errors.h"

#include <chrono>

namespace ltlens::learn {

namespace {

class SoftViLearner : public Learner {
public:
    explicit SoftViLearner(SoftViConfig config)
        : m_config(config)
    {}
    std::string name() const override { return "soft-vi"; }

    TrainedPolicy train(const RlTask& task, std::uint64_t /*seed: exact*/, std::stop_token stop,
                        const ProgressCallback& progress) const override
    {
        const auto start = std::chrono::steady_clock::now();
        auto solved = task.solveExactly(m_config, stop);
        if (!solved)
            throw InputError("learner soft-vi needs an enumerable environment; '" + task.envName() +
                             "' is not (use ppo or sac)");
        if (stop.stop_requested())
            throw Cancelled();
        SoftViSolution& solution = *solved;
        TrainedPolicy out;
        out.table = std::move(solution.logPolicy);
        out.stats.updates = solution.stats.iterations;
        // The learning curve of an exact learner is its Bellman residual per sweep.
        for (size_t k = 0; k < solution.stats.residuals.size(); ++k) {
            TrainProgress p;
            p.steps = static_cast<std::int64_t>(k + 1);
            p.totalSteps = solution.stats.iterations;
            p.valueLoss = solution.stats.residuals[k];
            out.stats.curve.push_back(p);
        }
        if (progress && !out.stats.curve.empty())
            progress(out.stats.curve.back());
        out.stats.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return out;
    }

private:
    SoftViConfig m_config;
};

} // namespace

std::unique_ptr<Learner> makeSoftViLearner(const SoftViConfig& config)
{
    return std::make_unique<SoftViLearner>(config);
}

} // namespace ltlens::learn
