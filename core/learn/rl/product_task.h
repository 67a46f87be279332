#pragma once

#include "automaton/fspa.h"
#include "automaton/reward.h"
#include "logic/explanation.h"
#include "logic/predicate.h"
#include "rl_task.h"

#include <ltlens/environment.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ltlens::learn {

// Any simulator environment with a candidate's automaton, as a task for RL learners (the paper's
// product MDP): the automaton reads the predicates after every policy step; the episode ends when
// the environment ends it (a crash, a hazard: whatever the formula says, as in the paper), when
// the automaton reaches goal or trap, or at the environment's time limit. Rewards are the
// automaton's transition rewards, or with Reward::Environment the environment's own reward (a
// target trained without a formula; the automaton then stays pending). Immutable; shared by every
// environment instance and learner thread.
class ProductTask : public RlTask {
public:
    enum class Reward { Automaton, Environment };
    // InputError naming the predicate when its feature is not one of the environment's. Without
    // a spec the automaton stays pending and pays nothing: only the environment's ends and the
    // time limit end an episode.
    ProductTask(std::shared_ptr<const env::Environment> environment, std::string name,
                std::optional<logic::Explanation> spec, const logic::PredicateSet& predicates,
                automaton::RewardConfig reward, Reward kind = Reward::Automaton);

    std::string envName() const override { return m_name; }
    int obsDim() const override { return m_obsDim; }
    ActionSpace actionSpace() const override;
    int maxEpisodeSteps() const override { return m_maxSteps; }
    std::unique_ptr<RlEnv> makeEnv() const override;

    // Hindsight relabelling, for environments with a goal layout: the automaton reads the
    // features the environment reads back from the relabelled observation.
    bool goalConditioned() const override { return m_goal.has_value(); }
    GoalLayout goalLayout() const override;
    RlEnv::Step relabel(std::span<float> next, bool envEnded) const override;

    const env::Environment& environment() const { return *m_env; }
    bool hasSpec() const { return m_spec.has_value(); }
    Reward rewardKind() const { return m_kind; }
    int featureCount() const { return m_featureCount; }
    int predicateCount() const { return m_predicates.size(); }
    // Predicate robustness values of a state's features, in the predicate set's order.
    void robustness(std::span<const double> features, std::span<double> rho) const;
    // rho_F and rho_G of a state's features (InputError without a spec).
    std::pair<double, double> partRobustness(std::span<const double> features) const;
    const automaton::RewardConfig& reward() const { return m_reward; }

    // One policy step of the product from automaton state q, given the features after the
    // step: the reward and termination the environment gives (shared with relabelling), and the
    // next q. `environmentReward` is StepResult::reward.
    struct Transition {
        RlEnv::Step step;
        int q = automaton::Fspa::kPending;
    };
    Transition transition(int q, std::span<const double> featuresAfter, bool envEnded,
                          double environmentReward) const;

private:
    std::shared_ptr<const env::Environment> m_env;
    std::string m_name;
    std::optional<logic::Explanation> m_spec;
    logic::PredicateSet m_predicates;
    std::vector<int> m_featureOf;
    automaton::RewardConfig m_reward;
    Reward m_kind;
    int m_featureCount = 0;
    int m_obsDim = 0;
    int m_maxSteps = 0;
    bool m_observesAutomaton = false;
    std::optional<env::GoalLayout> m_goal;
};

// The environment with its automaton state, stepped by RL learners and by rollouts of a policy
// (which also read its features, its state and its last step).
class ProductEnv : public RlEnv {
public:
    explicit ProductEnv(const ProductTask& task);
    void reset(std::mt19937_64& rng, std::span<float> obs) override;
    Step step(std::span<const float> action, std::mt19937_64& rng, std::span<float> obs) override;
    void achievedGoal(std::span<float> out) const override { m_sim->achievedGoal(out); }

    // Continues from a saved state with the automaton in `q` (rollouts from stored states,
    // tests); writes the observation.
    void setState(std::span<const double> state, int q, std::span<float> obs);
    env::Simulator& simulator() { return *m_sim; }
    const env::Simulator& simulator() const { return *m_sim; }
    // Feature values of the current state.
    std::span<const double> features() const { return m_features; }
    int automatonState() const { return m_q; }
    // What the last step did (all false after reset).
    const env::StepResult& lastStep() const { return m_last; }

private:
    void observe(std::span<float> obs) const;

    const ProductTask& m_task;
    std::unique_ptr<env::Simulator> m_sim;
    std::vector<double> m_features;
    int m_q = automaton::Fspa::kPending;
    env::StepResult m_last;
};

} // namespace ltlens::learn
