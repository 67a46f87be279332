#pragma once

#include "automaton/reward.h"
#include "learn/rl/rl_config.h"
#include "learn/soft_kernels.h"
#include "logic/explanation.h"
#include "logic/predicate.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ltlens {

namespace env {
class Environment;
struct FiniteModel;
struct RegisteredType;
} // namespace env

namespace search {
struct ExactHooks;
}

struct EnvironmentConfig {
    // A built-in's name (env/builtins.cpp; the first one when the experiment names none),
    // "plugin" or "python".
    std::string type;
    // The configured environment, made from its settings when the experiment is read. Shared and
    // immutable.
    std::shared_ptr<const env::Environment> simulator;
    std::string settingsJson = "{}"; // its settings with defaults filled in (Environment::settings)
    int maxSteps = 0;                // the environment's time limit (Environment::maxSteps)
    // Built-ins: their registration (exact path, inline and file settings); nullptr for plugins.
    const env::RegisteredType* builtin = nullptr;
    // A built-in's settings when none are given; toJson writes settings only when they differ.
    std::string defaultSettingsJson = "{}";
    // An environment without exact hooks of its own that gives a finite model
    // (Environment::finiteModel): it takes the generic exact path.
    std::shared_ptr<const env::FiniteModel> finite;
    // Plugins: the path as the experiment gives it, the file it resolved to, its SHA-256, and the
    // environment's own name (the ltlens_env of its policies).
    std::string pluginGiven;
    std::filesystem::path plugin;
    std::string pluginHash;
    std::string pluginName;
    // Python environments: the fields of "environment" that name the code (module, class, path,
    // features, python_path, max_steps) as given; the plugin fields above hold the class's source
    // file, the SHA-256 of its sources and its name.
    std::string pythonFieldsJson;

    bool userCode() const { return type == "plugin" || type == "python"; }
    // The name policy files carry in ltlens_env: the type, or a plugin's own name.
    const std::string& name() const { return userCode() ? pluginName : type; }
    // The hooks of an environment with an exact model, nullptr for simulator-only ones.
    const search::ExactHooks* exactHooks() const;
    bool exact() const { return exactHooks() != nullptr; }
};

struct LearnerConfig {
    std::string type = "soft-vi";
    double gamma = 0.99;
    double temperature = 0.003; // in reward units (scale 1)
    double tolerance = 1e-10;   // sup-norm change of the values, relative to the reward scale
    int maxSweeps = 20000;
    int andersonMemory = 5; // 0 disables the acceleration
    // Soft VI for candidates: pick each candidate's temperature so that its mean normalised
    // entropy on the evaluation states matches the target's (docs/learners.md).
    bool calibrateTemperature = false;
    // Speed switches of exact soft VI, which leave every value within the solver's tolerance
    // (docs/learners.md): a candidate's values start from an evaluated relative's, the inner
    // loops run vectorised or scalar, and twins (the same product MDP) share one solve.
    bool warmStart = false;
    learn::Kernels kernels = learn::Kernels::Vectorised;
    bool shareTwins = true; // a candidate whose product equals an evaluated one's copies it

    // Which of N_rep RL replicates scores the candidate: the most entropic (the paper's text),
    // the highest return (a training that failed is no optimiser of the formula, and its KL
    // says nothing about it), or the highest utility, i.e. the lowest wKL (Algorithm 2).
    enum class KeepReplicate { MostEntropic, BestReturn, BestUtility };
    KeepReplicate keepReplicate = KeepReplicate::MostEntropic;
    // Racing: the most replicates a candidate in contention gets before the race stops.
    int maxReplicates = 3;
    learn::PpoConfig ppo;   // type "ppo"
    learn::SacConfig sac;   // type "sac"
    std::uint64_t seed = 1; // RL learners: the seed of target training (candidates derive theirs)
    // RL candidates: each formula derives its own seeds (PerFormula), or replicate r of every
    // candidate starts from the same network and episode seeds (Shared: common random numbers,
    // so that two formulas' trainings differ only where their rewards do; docs/learners.md).
    enum class CandidateSeeds { PerFormula, Shared };
    CandidateSeeds candidateSeeds = CandidateSeeds::PerFormula;

    // The seed of a candidate's job `job` ("0", "1", ... for replicates, "episodes"), by the rule
    // above; `spec` is the candidate's canonical formula in the reference syntax.
    std::uint64_t candidateSeed(const std::string& spec, const std::string& job) const;
};

struct TargetConfig {
    std::optional<std::filesystem::path> policy; // a policy file
    std::optional<std::string> spec;             // or train a target for this spec
    std::optional<LearnerConfig> learner;        // learner for `spec`; default: the experiment's
};

enum class KlDirection { CandidateTarget, TargetCandidate };
// TargetVisits: the states the target visits, each weighted by its expected visits (the exact
// counterpart of the paper's states sampled from target rollouts).
enum class EvaluationStates { All, CandidateNonTrap, BothNonTrap, TargetVisits };
// What ranks the candidates (docs/method.md): the paper's wKL between a policy trained for the
// candidate and the target, or the optimality gap of the target itself under the candidate's
// reward, which trains nothing.
enum class ScoreKind { Wkl, OptimalityGap };

struct EvaluationConfig {
    KlDirection kl = KlDirection::CandidateTarget;
    bool weighted = true;
    EvaluationStates states = EvaluationStates::All;
    int episodes = 200; // Monte-Carlo episodes where no exact return exists
    int samples = 5000; // |B|: states sampled from target rollouts (continuous)
    // Continuous actions: compare the clipped actions the environment executes (true), or the
    // Gaussians before clipping (false, as the reference code).
    bool clippedKl = true;
    double returnThreshold = 0.05;  // R_th: candidates with mean return <= R_th are filtered out
    double nearTieTolerance = 0.01; // relative wKL band reported as near ties of the best
    // Exact models: the target's and a uniform policy's satisfaction of each candidate's formula
    // (two more propagations per candidate; CandidateEvaluation::targetSatisfaction).
    bool fidelity = true;
    ScoreKind score = ScoreKind::Wkl;
    // Optimality gap: the temperature of the soft improvement step; 0 fits it per candidate by
    // maximum likelihood ("fit", the default).
    double gapTemperature = 0.0;
    // Optimality gap on simulators: the sampled states branched from, the atoms per state of a
    // box task (discrete tasks branch on every action), the branches per atom and the
    // independent replicates.
    int gapStates = 500;
    int gapActions = 8;
    int gapRollouts = 4;
    int gapReplicates = 3;
};

enum class StartDistribution { BitVectors, Classes };

// How `search` looks for the answer (docs/method.md, "Choosing the search").
enum class SearchStrategy {
    Paper,      // the paper's multi-start search with search.starts starts
    Exhaustive, // every class
    Auto,       // every class when its estimated cost fits the budget, else adaptive starts
    Racing      // RL candidates: successive halving over every class, then replicates
};
std::string toString(SearchStrategy s);

struct SearchConfig {
    SearchStrategy strategy = SearchStrategy::Auto;
    double budgetSeconds = 600.0; // auto: the wall time the search may plan for
    int confirmations = 3;        // auto: starts that must end at the best before it stops
    // racing: halving rounds, the first trains 1/2^(rounds-1) of the steps; 0 = chosen from the
    // number of trainable classes so that about kRaceFinalists reach the full budget
    int racingRounds = 0;
    // racing: replicates per candidate in the last `replicatedRounds` halving rounds, which rank
    // by the better one
    int semifinalReplicates = 2;
    int replicatedRounds = 1;
    int starts = 10;
    int maxSteps = 10;      // N_max
    int extensionSteps = 3; // N_ext
    bool expansion = true;
    bool clauses = true;
    bool unusedPredicates = false;
    std::uint64_t seed = 1;
    StartDistribution startDistribution = StartDistribution::BitVectors;
};

struct Experiment {
    std::filesystem::path file; // where it was read from (empty when built in code)
    std::string name = "experiment";
    EnvironmentConfig environment;
    logic::PredicateSet predicates;
    TargetConfig target;
    LearnerConfig learner;
    automaton::RewardConfig reward;
    EvaluationConfig evaluation;
    SearchConfig search;

    logic::SpaceOptions spaceOptions() const
    {
        return {predicates.size(), search.clauses, search.unusedPredicates};
    }
};

// Reads and validates an experiment. Unknown fields, wrong types and out-of-range values throw
// InputError naming the file and the field (e.g. "exp.json: search.starts: expected an integer").
// `overrides` are "a.b=value" settings applied before validation (value is JSON, else a string).
Experiment loadExperiment(const std::filesystem::path& file,
                          const std::vector<std::string>& overrides = {});
Experiment parseExperiment(const std::string& text, const std::filesystem::path& file,
                           const std::vector<std::string>& overrides = {});

// The experiment with every default filled in, paths as given relative to the file's folder;
// except some that are written only where they differ from their default, so that stored
// evaluation contexts stay the same (see toCompleteJson).
nlohmann::json toJson(const Experiment& e);
// toJson with those too: every field a file can set (the other learner's settings included),
// for the explorer's editor. Reading it back gives the same experiment.
nlohmann::json toCompleteJson(const Experiment& e);

std::string toString(KlDirection d);
std::string toString(EvaluationStates s);
std::string toString(ScoreKind s);
std::string toString(StartDistribution s);

} // namespace ltlens
