#pragma once

#include "experiment/experiment.h"
#include "search/evaluation.h"
#include "search/local_search.h"
#include "search/racing.h"
#include "search/search_runner.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ltlens::store {

// Everything a finished run reports; the exporters turn it into files.
struct RunResult {
    std::string command;       // search | exhaustive | evaluate
    nlohmann::json experiment; // resolved experiment
    // The experiment file the run read, absolute: its relative paths (a map, a plugin, a Python
    // module's folder) are relative to it. Empty when unknown (results from before it was kept).
    std::string experimentFile;
    std::vector<std::string> predicateNames;
    std::int64_t spaceStrings = 0;
    int spaceClasses = 0;
    std::optional<logic::Explanation> targetSpec;
    std::string targetDescription;
    std::vector<search::SearchTrace> searches;
    std::vector<search::CandidateEvaluation> evaluations; // ranked, best first
    search::Answer answer;
    std::optional<search::Landscape> landscape;
    double wallSeconds = 0.0;
    int threads = 1;
    // What the search did and why, as the run that made it says (auto's estimates); a run read
    // back from a store has none (strategySummary gives what it keeps).
    std::string strategy;
    // search.strategy = racing: the halving rounds and the candidates dropped on the way, at
    // the steps they were trained for (never an answer: `evaluations` holds the finalists).
    std::vector<search::RaceRound> raceRounds;
    std::vector<search::CandidateEvaluation> raceEliminated;
    // Of the race's judgements (every candidate at every round and replicate count): those this
    // process trained, and those a stopped run of the same inputs had kept in the store.
    int racePhasesComputed = 0;
    int racePhasesRecalled = 0;
};

// A result with the run's context filled in; searches, evaluations and answer come later.
RunResult newRunResult(const std::string& command, const Experiment& experiment,
                       const std::optional<logic::Explanation>& targetSpec,
                       const std::string& targetDescription, const logic::ExplanationSpace& space,
                       int threads);

// What the search did, from what the run keeps (results.json's "strategy"): the command for
// exhaustive and landscape runs; for a search its strategy, and for auto whether it evaluated
// every class or how many starts it made.
std::string strategySummary(const RunResult& run);

// The answer of a run read back (a store, results.json) from its evaluations, by the rule its
// experiment's settings name: its near-tie tolerance, and a race's answer by replicate means.
search::Answer answerOfRead(const RunResult& run);
nlohmann::json toResultsJson(const RunResult& run);
std::string evaluationsCsv(const RunResult& run);
std::string searchesCsv(const RunResult& run);
// The paper's Table I layout: Search | Explanation | wKL div. | Searched specs [%], one row per
// search sorted by wKL, the target's rows in bold when the target spec is known. For an
// exhaustive run: the top candidates.
std::string tableMarkdown(const RunResult& run, int topRows = 20);
std::string tableLatex(const RunResult& run, int topRows = 20);

// Writes results.json, evaluations.csv, searches.csv, table.md, table.tex into dir (created if
// needed). InputError when the folder cannot be written.
void writeRunFiles(const RunResult& run, const std::filesystem::path& dir);

// Whether the run ranks by the optimality gap (evaluation.score), and the score column's
// heading: "wKL div." or "Opt. gap" ("... [-]" in LaTeX); for runs side by side the one they
// share, or both names when they differ.
bool rankedByGap(const RunResult& run);
std::string scoreHeading(const RunResult& run, bool latex);
std::string scoreHeading(const std::vector<RunResult>& runs);

// "8.00e-08" style and "$8.00\times10^{-8}$" style numbers.
std::string scientific(double v, int digits = 2);
std::string latexScientific(double v, int digits = 2);

} // namespace ltlens::store
