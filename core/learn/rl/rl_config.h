#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ltlens::learn {

// PPO settings (docs/learners.md). Defaults are chosen for speed on one CPU thread: few large
// minibatches instead of Stable-Baselines3's many of 64. The paper's settings for its grid game
// are in docs/learners.md (and `bench-learners --paper`).
struct PpoConfig {
    std::int64_t steps = 300000; // environment steps in total
    int envs = 16;               // environments stepped side by side, one batched forward
    int rolloutSteps = 256;      // steps per environment per rollout
    int minibatch = 1024;
    int epochs = 10;
    double learningRate = 3e-4;
    double clip = 0.2;
    double gaeLambda = 0.95;
    double entropyCoef = 0.01;
    double valueCoef = 0.5;
    double maxGradNorm = 0.5;
    std::vector<int> hidden{64, 64};
    std::string activation = "tanh"; // tanh | relu
    double logStdInit = 0.0;         // Gaussian heads
    bool stateDependentStd =
        false; // Gaussian heads: log-std from the network instead of a parameter
    bool normalizeObservations = false;
    bool normalizeAdvantages = true;
    // The network's input: "observation" (the environment's, as documented) or a task's named
    // input features (RlTask::inputFeatures; capture-the-flag has "cells").
    std::string features = "observation";
    int replicates = 1; // the paper's N_rep when PPO optimises candidates: keep the most entropic
};

// SAC settings; defaults follow the paper's parking setup where it fits one CPU thread.
struct SacConfig {
    std::int64_t steps = 100000;
    std::int64_t bufferSize = 1000000;
    int batch = 256;
    int learningStarts = 1000;
    double learningRate = 1e-3;
    double tau = 0.05;      // Polyak factor of the target critics
    int trainFrequency = 1; // environment steps between updates
    int gradientSteps = 1;  // updates each time
    std::vector<int> hidden{256, 256};
    bool her = false;          // hindsight relabelling for goal-conditioned tasks
    int herSampledGoals = 4;   // relabelled goals per real one ("future" strategy)
    double initialAlpha = 1.0; // entropy temperature, tuned towards -|A|
    int replicates = 1;
};

// One point of a learning curve, reported after each rollout (PPO) or every few thousand
// steps (SAC).
struct TrainProgress {
    std::int64_t steps = 0;
    std::int64_t totalSteps = 0;
    int episodes = 0;               // finished so far
    double meanEpisodeReturn = 0.0; // over the last 100 finished episodes
    double meanEpisodeLength = 0.0;
    double policyLoss = 0.0;
    double valueLoss = 0.0; // PPO value loss, SAC critic loss
    double entropy = 0.0;   // mean policy entropy (SAC: -log pi)
    double extra = 0.0;     // PPO: clip fraction; SAC: alpha
};
using ProgressCallback = std::function<void(const TrainProgress&)>;

struct TrainStats {
    std::int64_t envSteps = 0;
    int updates = 0;
    double seconds = 0.0;
    // Where the time went: stepping environments, forward passes while collecting, updates.
    double envSeconds = 0.0;
    double forwardSeconds = 0.0;
    double updateSeconds = 0.0;
    bool cancelled = false;
    std::vector<TrainProgress> curve;
};


} // namespace ltlens::learn
