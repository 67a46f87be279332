// Capture-the-flag's 18,432-state model through the generic finite-model path and through its
// factored product, side by side in one run: the median time per candidate over a seeded sample
// of classes, one thread, and the ratio. A benchmark, not a test.
//   bench_finite_path [CANDIDATES]   (default 200)
#include "env/ctf/ctf_environment.h"
#include "env/ctf/ctf_policy.h"
#include "env/ctf/ctf_setup.h"
#include "experiment/experiment.h"
#include "learn/finite_product.h"
#include "logic/space.h"
#include "search/exact_evaluator.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>

using namespace ltlens;

namespace {

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv)
{
    const int candidates = argc > 1 ? std::max(1, std::atoi(argv[1])) : 200;
    const Experiment ex =
        loadExperiment(LTLENS_SOURCE_DIR "/resources/experiments/ctf_paper.json");
    const auto model = search::loadCtfModel(ex);
    const auto target =
        policy::ctfLogPolicy(policy::TorchScriptPolicy::load(*ex.target.policy), *model);
    const auto t0 = std::chrono::steady_clock::now();
    const auto finite = env::ctf::finiteModelOf(model);
    const double convert =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const search::ExactEvaluator factored(
        ex, std::make_shared<learn::CtfProduct>(*model, ex.predicates), target, std::nullopt);
    const search::ExactEvaluator generic(
        ex, std::make_shared<learn::FiniteProduct>(finite, env::ctf::featureNames(), ex.predicates),
        target, std::nullopt);
    const logic::ExplanationSpace space(ex.spaceOptions(), ex.predicates.names());
    std::vector<size_t> order(space.classes().size());
    for (size_t k = 0; k < order.size(); ++k)
        order[k] = k;
    std::shuffle(order.begin(), order.end(), std::mt19937_64(7));
    order.resize(std::min(order.size(), static_cast<size_t>(candidates)));
    std::vector<double> a, b;
    double worst = 0.0;
    // Alternating, so that both paths see the same machine state.
    for (size_t k : order) {
        const auto& e = space.classes()[k].canonical;
        const auto ra = factored.evaluate(e);
        const auto rb = generic.evaluate(e);
        a.push_back(ra.seconds * 1e3);
        b.push_back(rb.seconds * 1e3);
        worst = std::max(worst, std::abs(ra.wkl - rb.wkl));
    }
    std::printf("capture-the-flag, %d states, %zu transitions; model to finite model %.3f s\n",
                finite->stateCount, finite->next.size(), convert);
    std::printf("one candidate, 1 thread, %zu classes (median): factored %.1f ms, generic %.1f ms, "
                "ratio %.2f; largest wKL difference %.1e\n",
                order.size(), median(a), median(b), median(b) / median(a), worst);
    return 0;
}
