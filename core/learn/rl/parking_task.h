#pragma once

#include "automaton/fspa.h"
#include "automaton/reward.h"
#include "env/parking/parking.h"
#include "logic/explanation.h"
#include "logic/predicate.h"
#include "rl_task.h"

#include <memory>
#include <optional>
#include <vector>

namespace ltlens::env::parking {
class ParkingSim;
}

namespace ltlens::learn {

// Parking with a candidate's automaton, as a task for RL learners (the paper's product MDP):
// the automaton reads the predicates after every policy step; the episode ends when the ego car
// touches a wall or the other car (whatever the formula says, as in the paper), when the
// automaton reaches goal or trap, or after 250 steps. Rewards are the automaton's transition
// rewards (dense by default for parking, as in the paper's reference code). Immutable; shared by
// every environment.
class ParkingTask : public RlTask {
public:
    // InputError naming the predicate when its feature is not a parking feature. Without a spec
    // (a target trained for something else) the automaton stays pending and pays nothing: only
    // crashes and the time limit end an episode.
    ParkingTask(std::optional<logic::Explanation> spec, const logic::PredicateSet& predicates,
                automaton::RewardConfig reward);

    std::string envName() const override { return "parking"; }
    int obsDim() const override { return env::parking::kObservationSize; }
    ActionSpace actionSpace() const override
    {
        return {ActionSpace::Kind::Box, env::parking::kActionDim};
    }
    int maxEpisodeSteps() const override { return env::parking::kMaxSteps; }
    std::unique_ptr<RlEnv> makeEnv() const override;

    // Hindsight relabelling (SAC with HER): the desired goal is the observation's goal block
    // [x, y, 0, 0, cos h, sin h]; an achieved goal is the ego car's pose in that form (zero
    // velocity, so relabelled goals look like real ones). The automaton reads the relabelled
    // d_ego_goal with the stored d_ego_other and d_ego_wall; a crash stays terminal.
    bool goalConditioned() const override { return true; }
    GoalLayout goalLayout() const override
    {
        return {env::parking::kGoalOffset, env::parking::kGoalBlock};
    }
    RlEnv::Step relabel(std::span<float> next, bool envEnded) const override;

    bool hasSpec() const { return m_spec.has_value(); }
    int predicateCount() const { return m_predicates.size(); }
    // Predicate robustness values of a state, in the predicate set's order.
    void robustness(const env::parking::State& s, std::span<double> rho) const;
    void robustness(const env::parking::Features& f, std::span<double> rho) const;
    // rho_F and rho_G of a state (InputError without a spec).
    std::pair<double, double> partRobustness(const env::parking::State& s) const;
    std::pair<double, double> partRobustness(const env::parking::Features& f) const;
    const automaton::RewardConfig& reward() const { return m_reward; }

private:
    std::optional<logic::Explanation> m_spec;
    logic::PredicateSet m_predicates;
    std::vector<int> m_featureOf;
    automaton::RewardConfig m_reward;
};

// One policy step of the product from automaton state q, given the features after the step:
// the reward and termination ParkingEnv gives (shared with relabelling), and the next q.
struct ProductStep {
    RlEnv::Step step;
    int q = automaton::Fspa::kPending;
};
ProductStep productStep(const ParkingTask& task, int q, const env::parking::Features& after,
                        bool crashed);

// The parking environment with its automaton state, stepped by RL learners and by rollouts of a
// target policy (which need the state itself, for features and the GUI's drawing).
class ParkingEnv : public RlEnv {
public:
    explicit ParkingEnv(const ParkingTask& task);
    ~ParkingEnv() override;
    void reset(std::mt19937_64& rng, std::span<float> obs) override;
    Step step(std::span<const float> action, std::mt19937_64& rng, std::span<float> obs) override;
    void achievedGoal(std::span<float> out) const override;

    const env::parking::State& state() const { return m_state; }
    // Continues from `s` with the automaton in `q` (tests, and rollouts from stored states).
    void setState(const env::parking::State& s, int q = automaton::Fspa::kPending);
    int automatonState() const { return m_q; }
    bool crashed() const { return m_crashed; }

private:
    const ParkingTask& m_task;
    std::unique_ptr<env::parking::ParkingSim> m_sim;
    env::parking::State m_state;
    int m_q = automaton::Fspa::kPending;
    bool m_crashed = false;
};

} // namespace ltlens::learn
