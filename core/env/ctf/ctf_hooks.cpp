#include "env/ctf/ctf_hooks.h"

#include "env/ctf/ctf_policy.h"
#include "env/ctf/ctf_scene.h"
#include "env/ctf/ctf_setup.h"
#include "env/ctf/ctf_training.h"
#include "search/run_setup.h"

namespace ltlens::env::ctf {

namespace {

// The explorer's views of the model's states.
class CtfViews final : public search::StateViews {
public:
    explicit CtfViews(std::shared_ptr<const search::CtfSetup> setup)
        : m_setup(std::move(setup))
    {}
    std::string describeState(int s) const override
    {
        return stateCaption(*m_setup->model, m_setup->model->state(s));
    }
    Scene sceneOfState(int s) const override
    {
        return sceneOf(*m_setup->model, m_setup->model->state(s));
    }
    void predicateRobustness(int s, std::span<double> rho) const override
    {
        for (size_t i = 0; i < rho.size(); ++i)
            rho[i] = m_setup->product->robustness(s, static_cast<int>(i));
    }
    std::vector<std::string> actionNames() const override { return ctf::actionNames(); }
    bool discreteActions() const override { return true; }

private:
    std::shared_ptr<const search::CtfSetup> m_setup;
};

search::RunSetup prepare(const Experiment& experiment,
                         const std::optional<std::filesystem::path>& policyOverride,
                         std::stop_token stop)
{
    auto ctf = std::make_shared<const search::CtfSetup>(
        search::prepareCtf(experiment, policyOverride, stop));
    search::RunSetup setup;
    setup.evaluator = ctf->evaluator;
    setup.targetSpec = ctf->targetSpec;
    setup.targetDescription = ctf->targetDescription;
    setup.setupSeconds = ctf->setupSeconds;
    setup.uniformTarget = ctf->uniformTarget;
    setup.stateCount = ctf->model->stateCount();
    setup.views = std::make_shared<const CtfViews>(std::move(ctf));
    return setup;
}

search::ExactTarget trainTarget(const Experiment& ex, const logic::Explanation& spec,
                                const std::string& canonical,
                                const learn::ProgressCallback& progress, std::stop_token stop)
{
    auto model = search::loadCtfModel(ex, stop);
    auto product = std::make_shared<learn::CtfProduct>(*model, ex.predicates, stop);
    auto trained =
        search::trainCtfPolicy(product, spec, ex.learner, ex.reward, ex.learner.seed, stop,
                               ex.learner.type != "soft-vi" ? progress : learn::ProgressCallback{});
    const auto episode = product->episodeStats(trained.labels, trained.logPolicy);
    search::ExactTarget out;
    out.stats = trained.trained.stats;
    out.rl = ex.learner.type != "soft-vi";
    out.expectedReturn = episode.expectedReturn;
    out.goalProbability = episode.goalProbability;
    out.trapProbability = episode.trapProbability;
    out.meanLength = episode.meanLength;
    out.save = [model, network = trained.trained.network, table = std::move(trained.logPolicy),
                canonical](const std::filesystem::path& file,
                           policy::TorchScriptPolicy::Format format) {
        if (network)
            network->save(file, canonical, format);
        else
            policy::saveCtfTablePolicy(file, *model, table, canonical, format);
    };
    return out;
}

} // namespace

void benchLearners(const Experiment& experiment, const search::LearnerBenchOptions& options,
                   std::ostream& out, std::stop_token stop);

const search::ExactHooks& ctfHooks()
{
    static const search::ExactHooks hooks{&prepare, &trainTarget, &benchLearners};
    return hooks;
}

} // namespace ltlens::env::ctf
