#pragma once

// The ltlens SDK: what an environment gives ltlens so that policies acting in it can be explained
// by formulas over its features. Built-in environments and plugins implement the same classes.
// No Qt and no torch here; settings travel as nlohmann::json.
//
// ltlens owns the automaton, the rewards of a formula, the learners and the comparison with the
// target. The environment owns its dynamics, its observation, its features and its drawing.

#include <ltlens/finite_model.h>
#include <ltlens/scene.h>

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace ltlens::env {

// Raised when a plugin and the ltlens that loads it were built from different SDKs.
inline constexpr int kSdkVersion = 2;

// One measured quantity of a state; predicates compare it with a threshold
// ("d_goal < 0.5"). The unit and the description are shown to users.
struct Feature {
    std::string name;
    std::string unit;
    std::string description;
};

// Actions: an index in [0, size) (Discrete) or a vector in [-1, 1]^size (Box). `names` names each
// action (Discrete) or each dimension (Box) for the explorer's distribution view.
struct ActionSpace {
    enum class Kind { Discrete, Box };
    Kind kind = Kind::Discrete;
    int size = 0;
    std::vector<std::string> names;
    bool discrete() const { return kind == Kind::Discrete; }
};

// What one policy step did, besides moving the state.
struct StepResult {
    // The environment ended the episode (a crash, a goal region), whatever the formula says.
    bool ended = false;
    bool failure = false; // counted as a crash in episode statistics
    bool success = false; // counted as reaching the environment's own goal
    double reward = 0.0;  // the environment's own reward, for targets trained without a formula
};

// Where a goal-conditioned environment writes its desired goal in the observation, for
// hindsight relabelling: obs[offset .. offset + dim).
struct GoalLayout {
    int offset = 0;
    int dim = 0;
};

// One running episode. Each learner thread steps its own simulators; every random draw comes
// from the generator passed in, so a seed fixes the episode.
class Simulator {
public:
    virtual ~Simulator() = default;
    // Starts an episode.
    virtual void reset(std::mt19937_64& rng) = 0;
    // One policy step. Discrete: action[0] holds the index. Box: `size` values in [-1, 1].
    virtual StepResult step(std::span<const float> action, std::mt19937_64& rng) = 0;
    // Policy steps taken since reset.
    virtual int time() const = 0;
    // The observation the policy sees (Environment::observationSize floats).
    virtual void observe(std::span<float> obs) const = 0;
    // Feature values of the current state, in Environment::features order.
    virtual void features(std::span<double> values) const = 0;

    // The state as numbers, and back: ltlens keeps sampled states this way and shows them
    // later. loadState(saveState()) must continue exactly as the original would.
    virtual std::vector<double> saveState() const = 0;
    virtual void loadState(std::span<const double> state) = 0;

    // A drawing of the current state, and a one-line caption for the states table.
    virtual Scene scene() const = 0;
    virtual std::string caption() const = 0;

    // Goal-conditioned environments: the goal the last step achieved (GoalLayout::dim values).
    virtual void achievedGoal(std::span<float> /*out*/) const {}
};

// One configured environment: immutable, shared by every thread.
class Environment {
public:
    virtual ~Environment() = default;

    // Every setting with its default filled in. Part of the run store's keys: two environments
    // with equal settings must behave the same.
    virtual nlohmann::json settings() const = 0;
    virtual std::vector<Feature> features() const = 0;
    virtual int observationSize() const = 0;
    virtual ActionSpace actionSpace() const = 0;
    // The time limit of an episode, in policy steps.
    virtual int maxSteps() const = 0;
    virtual std::unique_ptr<Simulator> makeSimulator() const = 0;

    // A paragraph for the explorer's experiment panel (what the agent does, the layout).
    virtual std::string summary() const { return {}; }

    // True when the policy also observes the automaton's state: ltlens then appends it as one
    // float after the environment's observation (0 while pending).
    virtual bool observesAutomaton() const { return false; }

    // An environment with its own reward names it here ("goal-progress"): train-target
    // --reward NAME then trains for StepResult::reward instead of a formula.
    virtual std::string rewardName() const { return {}; }

    // Goal-conditioned environments (SAC with hindsight relabelling) override both: where the
    // goal sits, and the features of a state read back from an observation whose goal block was
    // rewritten.
    virtual std::optional<GoalLayout> goalLayout() const { return std::nullopt; }
    virtual void featuresOfObservation(std::span<const float> /*obs*/,
                                       std::span<double> /*values*/) const
    {
        throw std::logic_error("featuresOfObservation: not a goal-conditioned environment");
    }

    // An environment whose states can be enumerated gives its finite model (features in
    // features() order): ltlens then solves candidates exactly instead of training them.
    // Built once and shared; nullptr (the default) for simulator-only environments.
    virtual std::shared_ptr<const FiniteModel> finiteModel() const { return nullptr; }
};

// Settings an environment rejects. ltlens reports the message after the experiment's file and
// field, so say what is wrong and what is allowed: "goal.radius: must be positive".
class SettingsError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The descriptor of an environment type: its name (the ltlens_env of its policy files), a
// one-line description, and a factory that reads settings (an object; missing fields take their
// defaults) and throws SettingsError for any it rejects.
struct EnvironmentType {
    std::string name;
    std::string description;
    std::shared_ptr<const Environment> (*create)(const nlohmann::json& settings) = nullptr;
};

// Reads `settings[key]` when present, else `fallback`; a present value of the wrong type throws
// SettingsError naming the key.
template <class T>
T setting(const nlohmann::json& settings, const std::string& key, const T& fallback)
{
    const auto it = settings.find(key);
    if (it == settings.end())
        return fallback;
    try {
        return it->template get<T>();
    } catch (const nlohmann::json::exception&) {
        throw SettingsError(key + ": expected " + std::string(nlohmann::json(fallback).type_name()) +
                            ", got " + it->dump());
    }
}

// Throws SettingsError for any key of `settings` not in `known` (a misspelt setting must not be
// ignored silently).
inline void requireKnownSettings(const nlohmann::json& settings,
                                 const std::vector<std::string>& known)
{
    if (!settings.is_object())
        throw SettingsError("settings: expected an object, got " + settings.dump());
    for (const auto& item : settings.items()) {
        bool found = false;
        for (const auto& k : known)
            found = found || k == item.key();
        if (!found) {
            if (known.empty())
                throw SettingsError(item.key() + ": unknown setting (this environment has none)");
            std::string list;
            for (const auto& k : known)
                list += (list.empty() ? "" : ", ") + k;
            throw SettingsError(item.key() + ": unknown setting (known: " + list + ")");
        }
    }
}

} // namespace ltlens::env
