#pragma once
// An experiment on tests/data/python_envs/walk_envs.py: a Python class, three predicates over its
// position and a small PPO budget, for the tests of Python environments.
#include <nlohmann/json.hpp>
#include <string>

namespace ltlens::testing {

inline const std::string kPythonEnvs = LTLENS_SOURCE_DIR "/tests/data/python_envs";

inline nlohmann::json walkExperiment(const std::string& cls,
                                     const nlohmann::json& settings = nlohmann::json::object())
{
    nlohmann::json e = {
        {"name", "walk"},
        {"environment",
         {{"type", "python"},
          {"module", "walk_envs"},
          {"class", cls},
          {"path", kPythonEnvs},
          {"max_steps", 30}}},
        {"predicates",
         {{{"name", "psi_right"}, {"feature", "x"}, {"threshold", 1.0}, {"comparison", ">"}},
          {{"name", "psi_far"}, {"feature", "distance"}, {"threshold", 1.8}, {"comparison", ">"}},
          {{"name", "psi_left"}, {"feature", "x"}, {"threshold", -1.0}}}},
        {"target", {{"spec", "F(psi_right) & G(!psi_far)"}}},
        {"learner",
         {{"type", "ppo"},
          {"ppo",
           {{"steps", 2048},
            {"envs", 4},
            {"rollout_steps", 128},
            {"minibatch", 256},
            {"epochs", 2}}}}},
        {"evaluation", {{"samples", 100}, {"episodes", 4}, {"states", "candidate-non-trap"}}},
        {"search", {{"starts", 1}, {"max_steps", 2}, {"seed", 1}}}};
    if (!settings.empty())
        e["environment"]["settings"] = settings;
    return e;
}

} // namespace ltlens::testing
