#pragma once

#include "env/ctf/ctf_product.h"
#include "learn/rl/rl_task.h"

#include <memory>

namespace ltlens::learn {

// Capture-the-flag with a candidate's automaton, as a task that RL learners sample: blue acts,
// red follows its heuristic, the episode ends when the automaton reaches goal or trap, when blue
// dies, or after the environment's max_steps. Rewards are the product's arrival rewards, so an RL
// learner optimises the same objective as soft value iteration on CtfProduct.
class CtfTask : public RlTask {
public:
    CtfTask(std::shared_ptr<const CtfProduct> product, ArrivalLabels labels);

    std::string envName() const override { return "ctf"; }
    int obsDim() const override;
    ActionSpace actionSpace() const override;
    int maxEpisodeSteps() const override;
    std::unique_ptr<RlEnv> makeEnv() const override;
    // "cells": the one-hot cells of blue and of red, red alive, and red's offset from blue.
    std::optional<InputFeatures> inputFeatures(const std::string& name) const override;
    std::optional<SoftViSolution> solveExactly(const SoftViConfig& config,
                                               std::stop_token stop) const override
    {
        return m_product->solve(m_labels, config, stop);
    }

    const CtfProduct& product() const { return *m_product; }
    const ArrivalLabels& labels() const { return m_labels; }

private:
    std::shared_ptr<const CtfProduct> m_product;
    ArrivalLabels m_labels;
};

} // namespace ltlens::learn
