#pragma once

#include "automaton/fspa.h"
#include "automaton/reward.h"
#include "env/navigation/navigation.h"
#include "logic/explanation.h"
#include "logic/predicate.h"
#include "rl_task.h"

#include <memory>
#include <optional>
#include <vector>

namespace ltlens::env::navigation {
class NavigationSim;
}

namespace ltlens::learn {

// Navigation with a candidate's automaton, as a task for RL learners (the paper's product MDP):
// the automaton reads the predicates after every policy step; as in the reference code an
// episode ends when the car's centre enters a hazard or the goal (whatever the formula says),
// when the automaton reaches goal or trap, or after 500 steps. Rewards: the automaton's
// transition rewards (dense for navigation, as in the paper's reference code), or, for the paper's
// non-LTL target, the progress towards the goal (metres per step), +1 at the goal and -1 for
// entering a hazard. Immutable; shared by every environment.
class NavigationTask : public RlTask {
public:
    enum class Reward { Automaton, GoalProgress };
    // InputError naming the predicate when its feature is not a navigation feature. Without a
    // spec the automaton stays pending (Reward::Automaton then pays nothing).
    NavigationTask(std::optional<logic::Explanation> spec, const logic::PredicateSet& predicates,
                   automaton::RewardConfig reward, Reward kind = Reward::Automaton);

    std::string envName() const override { return "navigation"; }
    int obsDim() const override { return env::navigation::kObservationSize; }
    ActionSpace actionSpace() const override
    {
        return {ActionSpace::Kind::Box, env::navigation::kActionDim};
    }
    int maxEpisodeSteps() const override { return env::navigation::kMaxSteps; }
    std::unique_ptr<RlEnv> makeEnv() const override;

    bool hasSpec() const { return m_spec.has_value(); }
    Reward rewardKind() const { return m_kind; }
    int predicateCount() const { return m_predicates.size(); }
    void robustness(const env::navigation::Features& f, std::span<double> rho) const;
    std::pair<double, double> partRobustness(const env::navigation::Features& f) const;
    const automaton::RewardConfig& reward() const { return m_reward; }

private:
    std::optional<logic::Explanation> m_spec;
    logic::PredicateSet m_predicates;
    std::vector<int> m_featureOf;
    automaton::RewardConfig m_reward;
    Reward m_kind;
};

// The navigation environment with its automaton state, for learners and for rollouts that need
// the state itself (features, the GUI's drawing).
class NavigationEnv : public RlEnv {
public:
    explicit NavigationEnv(const NavigationTask& task);
    ~NavigationEnv() override;
    void reset(std::mt19937_64& rng, std::span<float> obs) override;
    Step step(std::span<const float> action, std::mt19937_64& rng, std::span<float> obs) override;

    const env::navigation::State& state() const;
    void setState(const env::navigation::State& s, int q = automaton::Fspa::kPending);
    int automatonState() const { return m_q; }
    bool enteredHazard() const { return m_hazard; }
    bool reachedGoal() const { return m_goal; }

private:
    const NavigationTask& m_task;
    std::unique_ptr<env::navigation::NavigationSim> m_sim;
    int m_q = automaton::Fspa::kPending;
    bool m_hazard = false;
    bool m_goal = false;
};

} // namespace ltlens::learn
