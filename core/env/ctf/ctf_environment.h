#pragma once

#include "env/ctf/ctf_model.h"
#include <ltlens/environment.h>

#include <filesystem>
#include <memory>
#include <mutex>

namespace ltlens {
struct EnvironmentConfig;
}

namespace ltlens::env::ctf {

// Capture-the-flag as an SDK environment: its settings (the map file and the rules), features,
// actions, a simulator and its scene. Its exact path (the enumerated model and soft value
// iteration on the product) is registered beside it (ctf_hooks.cpp).
class CtfEnvironment final : public Environment {
public:
    CtfEnvironment(std::filesystem::path map, Rules rules);

    const std::filesystem::path& mapFile() const { return m_map; }
    const Rules& rules() const { return m_rules; }

    nlohmann::json settings() const override;
    std::vector<Feature> features() const override;
    int observationSize() const override { return kObservationSize; }
    ActionSpace actionSpace() const override;
    int maxSteps() const override { return m_rules.maxSteps; }
    // The simulator steps the exact model's rules; the model is built on first use.
    std::unique_ptr<Simulator> makeSimulator() const override;
    std::string summary() const override;

private:
    std::filesystem::path m_map;
    Rules m_rules;
    mutable std::once_flag m_modelOnce;
    mutable std::shared_ptr<const CtfModel> m_model;
};

const EnvironmentType& ctfType();

// The model as the SDK's generic finite model: its successors row by row, blue's death as -1
// (the episode ends without a state), the features in featureNames() order, its captions and
// scenes. The generic exact path on it must agree with the factored one.
std::shared_ptr<const FiniteModel> finiteModelOf(std::shared_ptr<const CtfModel> model);

// The capture-the-flag environment of an experiment (InputError when it is another).
const CtfEnvironment& ctfEnvironment(const EnvironmentConfig& config);

} // namespace ltlens::env::ctf
