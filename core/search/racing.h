#pragma once

// search.strategy = racing (docs/method.md, "Racing"): RL candidates by successive halving.
// Every class is trained for a fraction of the learner's budget, the better half by wKL goes on
// from where its training stopped to twice the steps, and so on until the full budget; then the
// candidates still in contention get more replicates until Welch's t separates them from the
// best or they reach learner.max_replicates.

#include "evaluation.h"
#include "learn/rl/rl_config.h"
#include "rollout_evaluator.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

namespace ltlens::exec {
class WorkerPool;
}

namespace ltlens::search {

struct RaceRound {
    std::int64_t steps = 0; // environment steps every candidate of the round was trained for
    int candidates = 0;
    int survivors = 0;
    int replicates = 1; // trainings per candidate (search.semifinal_replicates in the last
                        // search.replicated_rounds halving rounds)
};

// search.racing_rounds = "auto" aims at this many finalists.
inline constexpr int kRaceFinalists = 6;

// The halving rounds that bring `trainableClasses` down to at most kRaceFinalists (1-10).
int racingRoundsFor(int trainableClasses);

struct RaceOutcome {
    // The candidates trained for the full budget, with every replicate they got.
    std::vector<CandidateEvaluation> finalists;
    // Every other candidate as last scored, at its round's steps (trainedSteps); not comparable
    // with the finalists' full-budget wKLs, so never an answer.
    std::vector<CandidateEvaluation> eliminated;
    std::vector<RaceRound> rounds;
    int replicateRounds = 0; // rounds of added replicates
    std::string summary;     // one line for the strategy field
    int phasesComputed = 0;  // judgements trained and scored by this call
    int phasesRecalled = 0;  // judgements taken from `RacePhases`
};

// Where a race keeps its phases, so that a stopped race continues: every judgement of a
// candidate after `steps` with `replicates` trainings. `recall` and `keep` are called from the
// pool's threads. A recalled phase is not trained again; a later phase of the same candidate
// trains from its seed to the later steps, which gives the same policies as continuing would
// (a session's trainings in pieces equal one training, bit for bit).
struct RacePhases {
    std::function<std::optional<CandidateEvaluation>(const logic::CanonicalKey& candidate,
                                                     std::int64_t steps, int replicates)>
        recall;
    std::function<void(const CandidateEvaluation& judged, std::int64_t steps, int replicates)> keep;
};

// Each learning-curve point of a race's training while it runs, from the worker's thread.
using RaceTrainingReport =
    std::function<void(const logic::Explanation& candidate, const learn::TrainProgress&)>;

// `onScored` sees every evaluation as it is made (for progress), from the calling thread.
// Results do not depend on the pool's thread count: every training has its own seed and the
// order of the halving is by (wKL, canonical string).
RaceOutcome race(const RolloutEvaluator& evaluator, const Experiment& experiment,
                 const std::vector<logic::Explanation>& candidates, exec::WorkerPool& pool,
                 std::stop_token stop,
                 const std::function<void(const CandidateEvaluation&)>& onScored = {},
                 const RacePhases& phases = {}, const RaceTrainingReport& onTraining = {});

} // namespace ltlens::search
