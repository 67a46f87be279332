#pragma once

// One episode of a Python environment: an instance of the user's class in this thread's host.
// The observation and features of the current state come with each reply and are kept here, so
// that observe() and features() cost no round trip.

#include "env/python/host_process.h"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <ltlens/environment.h>

namespace ltlens::env::python {

// What the host said about the class (the same for every host of an environment).
struct Description {
    std::string text; // as the host sent it
    std::string name;
    std::string summary;
    std::vector<Feature> features;
    int observationSize = 0;
    ActionSpace action;
    int maxSteps = 0;
    bool scene = false;
    bool caption = false;
    std::vector<std::filesystem::path> sources;
};

class PythonSimulator final : public Simulator {
public:
    PythonSimulator(std::shared_ptr<const Description> description,
                    std::shared_ptr<HostProcess> host);
    ~PythonSimulator() override;

    void reset(std::mt19937_64& rng) override;
    StepResult step(std::span<const float> action, std::mt19937_64& rng) override;
    int time() const override { return m_t; }
    void observe(std::span<float> obs) const override;
    void features(std::span<double> values) const override;
    // A state is its episode's seed and the actions since: Gymnasium has no way to set a state,
    // so loadState replays them (the class must be deterministic given its reset seed).
    std::vector<double> saveState() const override;
    void loadState(std::span<const double> state) override;
    Scene scene() const override;
    std::string caption() const override;

private:
    void startEpisode(std::uint64_t seed);
    void advance(std::span<const float> action, StepReply* reply);

    std::shared_ptr<const Description> m_d;
    std::shared_ptr<HostProcess> m_host;
    std::uint32_t m_id = 0;
    std::uint64_t m_seed = 0;
    int m_t = 0;
    size_t m_actionWidth = 1;
    std::vector<float> m_actions; // every action since reset, m_actionWidth numbers each
    std::vector<float> m_obs;
    std::vector<double> m_features;
};

} // namespace ltlens::env::python
