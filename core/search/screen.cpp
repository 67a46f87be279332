#include "screen.h"

#include "exec/worker_pool.h"
#include "logic/printers.h"
#include "util/errors.h"

#include <algorithm>

namespace ltlens::search {

namespace {

void sortScreenRows(std::vector<ScreenRow>& rows)
{
    std::sort(rows.begin(), rows.end(), [](const ScreenRow& a, const ScreenRow& b) {
        if (a.lift() != b.lift())
            return a.lift() > b.lift();
        if (a.targetSatisfaction != b.targetSatisfaction)
            return a.targetSatisfaction > b.targetSatisfaction;
        if (a.literals != b.literals)
            return a.literals < b.literals;
        return a.spec < b.spec;
    });
}

} // namespace

std::vector<ScreenRow> screenExact(const ExactEvaluator& evaluator,
                                   const logic::ExplanationSpace& space,
                                   const std::vector<std::string>& predicateNames,
                                   const automaton::RewardConfig& reward, exec::WorkerPool& pool)
{
    const learn::ExactProduct& product = evaluator.product();
    const Eigen::MatrixXd uniform =
        Eigen::MatrixXd::Constant(product.stateCount(), product.actionCount(),
                                  -std::log(static_cast<double>(product.actionCount())));
    auto rows = exec::parallelMap(
        pool, space.classes(), [&](const logic::ExplanationClass& c, const exec::JobContext&) {
            const auto labels = product.label(c.canonical, reward);
            ScreenRow row;
            row.key = c.key;
            row.spec = logic::toReference(c.canonical, predicateNames);
            row.literals =
                c.canonical.countIn(logic::Part::F) + c.canonical.countIn(logic::Part::G);
            row.targetSatisfaction =
                product.episodeStats(labels, evaluator.targetLogPolicy()).goalProbability;
            row.uniformSatisfaction = product.episodeStats(labels, uniform).goalProbability;
            return row;
        });
    sortScreenRows(rows);
    return rows;
}

std::vector<ScreenRow> screenSampled(const RolloutEvaluator& evaluator,
                                     const Experiment& experiment,
                                     const logic::ExplanationSpace& space, exec::WorkerPool& pool)
{
    if (evaluator.targetEpisodes().size() == 0)
        throw InputError("screen needs the fidelity episodes (evaluation.fidelity = true)");
    const auto names = experiment.predicates.names();
    auto rows = exec::parallelMap(
        pool, space.classes(), [&](const logic::ExplanationClass& c, const exec::JobContext&) {
            const learn::ProductTask task = productTaskOf(experiment, c.canonical);
            ScreenRow row;
            row.key = c.key;
            row.spec = logic::toReference(c.canonical, names);
            row.literals =
                c.canonical.countIn(logic::Part::F) + c.canonical.countIn(logic::Part::G);
            row.targetSatisfaction = satisfactionRate(evaluator.targetEpisodes(), task);
            row.uniformSatisfaction = satisfactionRate(evaluator.uniformEpisodes(), task);
            return row;
        });
    sortScreenRows(rows);
    return rows;
}

Screening screen(const Evaluator& evaluator, const Experiment& experiment,
                 const logic::ExplanationSpace& space, exec::WorkerPool& pool)
{
    if (const auto* exact = dynamic_cast<const ExactEvaluator*>(&evaluator))
        return {screenExact(*exact, space, experiment.predicates.names(), experiment.reward, pool),
                "exact"};
    const auto& sampled = dynamic_cast<const RolloutEvaluator&>(evaluator);
    return {screenSampled(sampled, experiment, space, pool),
            "Monte Carlo, " + std::to_string(sampled.targetEpisodes().size()) + " episodes each"};
}

} // namespace ltlens::search
