#include "memory_estimate.h"

#include "util/errors.h"
#include "util/memory_limit.h"

#include <ltlens/environment.h>

#include <algorithm>
#include <string>
#include <vector>

namespace ltlens::search {

namespace {

constexpr double kFloat = 4.0;  // torch tensors and learner buffers are float32
constexpr double kDouble = 8.0; // Eigen arrays of the exact model

// Parameters of an MLP with these layer sizes (input first).
double mlpParameters(const std::vector<int>& sizes)
{
    double n = 0.0;
    for (size_t k = 0; k + 1 < sizes.size(); ++k)
        n += (static_cast<double>(sizes[k]) + 1.0) * static_cast<double>(sizes[k + 1]);
    return n;
}

std::vector<int> layers(int inputs, const std::vector<int>& hidden, int outputs)
{
    std::vector<int> sizes{inputs};
    sizes.insert(sizes.end(), hidden.begin(), hidden.end());
    sizes.push_back(outputs);
    return sizes;
}

double hiddenUnits(const std::vector<int>& hidden)
{
    double n = 0.0;
    for (const int h : hidden)
        n += h;
    return n;
}

struct Part {
    std::string where; // "exp.json: learner.ppo.hidden"
    std::string what;  // "PPO training (mostly the networks)"
    double bytes = 0.0;
};

struct LearnerShape {
    int inputs = 0;
    int actions = 0;
    bool discrete = false;
};

// A trained network's weights, its gradients and Adam's two moments.
constexpr double kTrainedCopies = 4.0;

Part ppoPart(const learn::PpoConfig& c, const LearnerShape& s, const std::string& where)
{
    const int outputs = s.discrete ? s.actions : (c.stateDependentStd ? 2 : 1) * s.actions;
    const double networks = kTrainedCopies * kFloat *
                            (mlpParameters(layers(s.inputs, c.hidden, outputs)) +
                             mlpParameters(layers(s.inputs, c.hidden, 1)));
    const double n = static_cast<double>(c.envs) * c.rolloutSteps;
    const double buffers = n * (kFloat * (s.inputs + (s.discrete ? 1 : s.actions) + 5) + 1);
    // Autograd keeps every layer's output and its activation, and the backward pass as much
    // again, for both networks.
    const double batch = std::min<double>(c.minibatch, n);
    const double activations = 4.0 * kFloat * batch * (2.0 * hiddenUnits(c.hidden) + s.inputs);
    Part p{where + ".ppo.hidden", "PPO training (mostly its networks)",
           networks + buffers + activations};
    if (buffers > networks && buffers > activations) {
        p.where = where + ".ppo.rollout_steps";
        p.what = "PPO training (mostly its rollout buffers, envs x rollout_steps)";
    } else if (activations > networks) {
        p.where = where + ".ppo.minibatch";
        p.what = "PPO training (mostly a minibatch's activations)";
    }
    return p;
}

Part sacPart(const learn::SacConfig& c, const LearnerShape& s, const std::string& where)
{
    const double actor = mlpParameters(layers(s.inputs, c.hidden, 2 * s.actions));
    const double critic = mlpParameters(layers(s.inputs + s.actions, c.hidden, 1));
    // Actor and critics trained, the two target critics plain copies.
    const double networks = kFloat * (kTrainedCopies * (actor + 2.0 * critic) + 2.0 * critic);
    const double capacity = static_cast<double>(std::min(c.bufferSize, c.steps));
    // Observation, next observation, action, reward, achieved goal (at most an observation),
    // two flags and the episode's end.
    const double transition =
        kFloat * (2.0 * s.inputs + s.actions + 1 + (c.her ? s.inputs : 1)) + 2 + 8;
    const double buffer = capacity * transition;
    const double activations =
        4.0 * kFloat * c.batch * (3.0 * hiddenUnits(c.hidden) + 2.0 * s.inputs);
    Part p{where + ".sac.hidden", "SAC training (mostly its networks)",
           networks + buffer + activations};
    if (buffer > networks && buffer > activations) {
        p.where = where + ".sac.buffer_size";
        p.what = "SAC training (mostly its replay buffer)";
    } else if (activations > networks) {
        p.where = where + ".sac.batch";
        p.what = "SAC training (mostly a batch's activations)";
    }
    return p;
}

LearnerShape shapeOf(const Experiment& e, const LearnerConfig& l,
                     const std::function<int(const LearnerConfig&)>& learnerInputs)
{
    const auto& env = *e.environment.simulator;
    const env::ActionSpace a = env.actionSpace();
    const int inputs = learnerInputs ? learnerInputs(l)
                                     : env.observationSize() + (env.observesAutomaton() ? 1 : 0);
    return {inputs, a.size, a.discrete()};
}

} // namespace

double ppoBytes(const learn::PpoConfig& c, int inputs, int actions, bool discrete)
{
    return ppoPart(c, {inputs, actions, discrete}, "").bytes;
}

double sacBytes(const learn::SacConfig& c, int inputs, int actions)
{
    return sacPart(c, {inputs, actions, false}, "").bytes;
}

void requireRunMemory(const Experiment& experiment, const std::vector<MemoryPart>& exactParts,
                      const std::function<int(const LearnerConfig&)>& learnerInputs)
{
    const std::string file =
        experiment.file.empty() ? std::string("<experiment>") : experiment.file.string();
    std::vector<Part> parts;
    for (const MemoryPart& m : exactParts)
        parts.push_back({m.where, m.what, m.bytes});
    const auto addLearner = [&](const LearnerConfig& l, const std::string& path) {
        const LearnerShape shape = shapeOf(experiment, l, learnerInputs);
        if (l.type == "ppo")
            parts.push_back(ppoPart(l.ppo, shape, file + ": " + path));
        else if (l.type == "sac")
            parts.push_back(sacPart(l.sac, shape, file + ": " + path));
    };
    addLearner(experiment.learner, "learner");
    if (experiment.target.spec && !experiment.target.policy && experiment.target.learner)
        addLearner(*experiment.target.learner, "target.learner");
    if (!experiment.environment.exact()) {
        // The sampled states with their observations and both policies' Gaussians.
        const LearnerShape s = shapeOf(experiment, experiment.learner, learnerInputs);
        parts.push_back({file + ": evaluation.samples", "the evaluation's sample of states",
                         kDouble * experiment.evaluation.samples * (s.inputs + 4.0 * s.actions)});
    }

    double total = 0.0;
    for (const Part& p : parts) {
        requireMemory(p.bytes, p.where, p.what);
        total += p.bytes;
    }
    if (parts.size() > 1) {
        const auto largest =
            std::max_element(parts.begin(), parts.end(),
                             [](const Part& a, const Part& b) { return a.bytes < b.bytes; });
        requireMemory(total, largest->where,
                      "the run as a whole (its largest part: " + largest->what + ")");
    }
}

} // namespace ltlens::search
