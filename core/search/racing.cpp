#include "racing.h"

#include "exec/worker_pool.h"
#include "learn/rl/training_report.h"
#include "learner_factory.h"
#include "logic/printers.h"
#include "plausible_set.h"
#include "search_runner.h"
#include "util/errors.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <set>

namespace ltlens::search {

namespace {

// One candidate in the race: its task (which its trainings refer to) and its trainings.
struct Runner {
    logic::Explanation formula;
    logic::CanonicalKey key;
    std::string spec;
    std::unique_ptr<learn::ProductTask> task;
    std::vector<std::unique_ptr<learn::TrainingSession>> sessions; // replicate r at index r
    CandidateEvaluation last;
    bool trainable = true; // false: no evaluation state, scored without training
};

// A halving round's score: with several replicates the better one, so that a single failed
// training cannot drop a formula that its other training places well (the finals judge the
// replicates' mean, so optimism here costs only a finalist's place, never the answer's rule).
double halvingScore(const CandidateEvaluation& e)
{
    if (e.replicateWkl.empty())
        return e.wkl;
    return *std::min_element(e.replicateWkl.begin(), e.replicateWkl.end());
}

bool ranksBefore(const CandidateEvaluation& a, const CandidateEvaluation& b)
{
    const double sa = halvingScore(a), sb = halvingScore(b);
    if (sa != sb)
        return sa < sb;
    return a.spec < b.spec;
}

std::string stepsText(std::int64_t steps)
{
    if (steps >= 1000 && steps % 1000 == 0)
        return std::to_string(steps / 1000) + "k";
    return std::to_string(steps);
}

class Race {
public:
    Race(const RolloutEvaluator& evaluator, const Experiment& experiment, exec::WorkerPool& pool,
         std::stop_token stop, const std::function<void(const CandidateEvaluation&)>& onScored,
         const RacePhases& phases, const RaceTrainingReport& onTraining)
        : m_evaluator(evaluator)
        , m_experiment(experiment)
        , m_learner(makeLearner(experiment.learner))
        , m_pool(pool)
        , m_stop(std::move(stop))
        , m_onScored(onScored)
        , m_phases(phases)
        , m_onTraining(onTraining)
    {}

    RaceOutcome run(const std::vector<logic::Explanation>& candidates);

private:
    // Trains every runner's replicates 0..replicates-1 to `steps` (continuing where they
    // stopped, starting the missing ones) and scores it; side by side on the pool. A phase
    // `m_phases` recalls is taken as it is.
    void advance(std::vector<Runner*>& runners, std::int64_t steps, int replicates);
    CandidateEvaluation trainAndJudge(Runner& r, std::int64_t steps, int replicates);

    const RolloutEvaluator& m_evaluator;
    const Experiment& m_experiment;
    std::unique_ptr<learn::Learner> m_learner;
    exec::WorkerPool& m_pool;
    std::stop_token m_stop;
    const std::function<void(const CandidateEvaluation&)>& m_onScored;
    const RacePhases& m_phases;
    const RaceTrainingReport& m_onTraining;
    std::atomic<int> m_computed{0};
    std::atomic<int> m_recalled{0};
};

CandidateEvaluation Race::trainAndJudge(Runner& r, std::int64_t steps, int replicates)
{
    if (m_phases.recall)
        if (auto kept = m_phases.recall(r.key, steps, replicates)) {
            ++m_recalled;
            return std::move(*kept);
        }
    const LearnerConfig& lc = m_experiment.learner;
    std::vector<learn::TrainedPolicy> trained;
    for (int rep = 0; rep < replicates; ++rep) {
        if (rep >= static_cast<int>(r.sessions.size()))
            r.sessions.push_back(
                m_learner->start(*r.task, lc.candidateSeed(r.spec, std::to_string(rep)), m_stop));
        r.sessions[static_cast<size_t>(rep)]->trainTo(steps, m_stop,
                                                      learn::currentTrainingReport());
        trained.push_back(r.sessions[static_cast<size_t>(rep)]->policy());
    }
    const auto estimate = steps < m_learner->configuredSteps()
                              ? RolloutEvaluator::ReturnEstimate::Skip
                              : RolloutEvaluator::ReturnEstimate::RollOut;
    auto judged = m_evaluator.judge(r.formula, trained, m_stop, estimate);
    ++m_computed;
    if (m_phases.keep)
        m_phases.keep(judged, steps, replicates);
    return judged;
}

void Race::advance(std::vector<Runner*>& runners, std::int64_t steps, int replicates)
{
    auto scored = exec::parallelMap(m_pool, runners, [&](Runner* r, const exec::JobContext&) {
        if (!r->trainable)
            return r->last;
        learn::ProgressCallback report;
        if (m_onTraining)
            report = [&](const learn::TrainProgress& p) {
                // The round trains to `steps`, not to the learner's full budget.
                learn::TrainProgress phase = p;
                phase.totalSteps = steps;
                m_onTraining(r->formula, phase);
            };
        const learn::TrainingReportScope scope(std::move(report));
        return trainAndJudge(*r, steps, replicates);
    });
    for (size_t k = 0; k < runners.size(); ++k) {
        runners[k]->last = std::move(scored[k]);
        if (m_onScored)
            m_onScored(runners[k]->last);
    }
}

RaceOutcome Race::run(const std::vector<logic::Explanation>& candidates)
{
    const std::int64_t full = m_learner->configuredSteps();
    if (full <= 0)
        throw InputError("search.strategy = racing needs an RL learner (ppo or sac), not " +
                         m_experiment.learner.type);
    std::vector<Runner> all;
    std::set<logic::CanonicalKey> seen;
    for (const auto& c : candidates) {
        const auto canonical = logic::canonicalize(c);
        if (!seen.insert(logic::canonicalKey(canonical)).second)
            continue;
        Runner r;
        r.formula = canonical;
        r.key = logic::canonicalKey(canonical);
        r.spec = logic::toReference(canonical, m_experiment.predicates.names());
        r.task = std::make_unique<learn::ProductTask>(productTaskOf(m_experiment, canonical));
        // A candidate with no evaluation state is scored at once and never trained.
        r.trainable = m_evaluator.evaluationStateCount(canonical) > 0;
        if (!r.trainable)
            r.last = m_evaluator.judge(canonical, {}, m_stop);
        all.push_back(std::move(r));
    }
    RaceOutcome out;
    std::vector<Runner*> inPlay;
    for (auto& r : all) {
        if (r.trainable)
            inPlay.push_back(&r);
        else
            out.eliminated.push_back(r.last);
    }
    const int rounds = m_experiment.search.racingRounds > 0
                           ? m_experiment.search.racingRounds
                           : racingRoundsFor(static_cast<int>(inPlay.size()));
    for (int k = 0; k < rounds && !inPlay.empty(); ++k) {
        const std::int64_t steps = std::max<std::int64_t>(1, full >> (rounds - 1 - k));
        // The last halving rounds (the semifinal and, with replicated_rounds > 1, those before
        // it) rank by the better of several trainings; the final is replicated below.
        const bool halving = k + 1 < rounds;
        const bool replicated = halving && k + 1 + m_experiment.search.replicatedRounds >= rounds;
        const int replicates = replicated ? m_experiment.search.semifinalReplicates : 1;
        advance(inPlay, steps, replicates);
        RaceRound round{steps, static_cast<int>(inPlay.size()), static_cast<int>(inPlay.size()),
                        replicates};
        if (halving) {
            std::stable_sort(inPlay.begin(), inPlay.end(), [](const Runner* a, const Runner* b) {
                return ranksBefore(a->last, b->last);
            });
            const size_t keep = (inPlay.size() + 1) / 2;
            for (size_t i = keep; i < inPlay.size(); ++i) {
                out.eliminated.push_back(inPlay[i]->last);
                inPlay[i]->sessions.clear(); // a dropped candidate's trainings free their memory
            }
            inPlay.resize(keep);
            round.survivors = static_cast<int>(keep);
        }
        out.rounds.push_back(round);
    }
    // Replicates for the candidates in contention: every finalist gets a second one, then those
    // the tests cannot yet separate from the best get one more, up to learner.max_replicates.
    int replicates = 1;
    std::vector<Runner*> contention = inPlay;
    while (replicates < m_experiment.learner.maxReplicates && !contention.empty()) {
        ++replicates;
        advance(contention, full, replicates);
        ++out.replicateRounds;
        std::vector<CandidateEvaluation> finals;
        for (const Runner* r : inPlay)
            finals.push_back(r->last);
        const auto plausible = answerOf(finals, m_experiment.evaluation.nearTieTolerance).plausible;
        if (plausible.rule != PlausibleRule::Replicates || plausible.members.size() <= 1)
            break;
        contention.clear();
        for (Runner* r : inPlay)
            if (plausible.contains(r->last.key))
                contention.push_back(r);
    }
    for (const Runner* r : inPlay)
        out.finalists.push_back(r->last);
    std::string path;
    for (const auto& round : out.rounds)
        path += (path.empty() ? "" : ", ") + std::to_string(round.candidates) + " at " +
                stepsText(round.steps) +
                (round.replicates > 1 ? " (" + std::to_string(round.replicates) + " replicates)"
                                      : std::string());
    out.summary = "racing: " + path + " steps; up to " + std::to_string(replicates) +
                  " replicates for the candidates in contention";
    out.phasesComputed = m_computed;
    out.phasesRecalled = m_recalled;
    return out;
}

} // namespace

int racingRoundsFor(int trainableClasses)
{
    int rounds = 1;
    for (int n = trainableClasses; n > kRaceFinalists && rounds < 10; n = (n + 1) / 2)
        ++rounds;
    return rounds;
}

RaceOutcome race(const RolloutEvaluator& evaluator, const Experiment& experiment,
                 const std::vector<logic::Explanation>& candidates, exec::WorkerPool& pool,
                 std::stop_token stop,
                 const std::function<void(const CandidateEvaluation&)>& onScored,
                 const RacePhases& phases, const RaceTrainingReport& onTraining)
{
    return Race(evaluator, experiment, pool, std::move(stop), onScored, phases, onTraining)
        .run(candidates);
}

} // namespace ltlens::search
