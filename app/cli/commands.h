#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace ltlens::cli {

// Each command adds its subcommand and returns it with the function that runs it once parsed.
struct Command {
    CLI::App* app;
    std::function<int()> run;
};

Command addSpaceCommand(CLI::App& app);
Command addCanonCommand(CLI::App& app);
Command addEvaluateCommand(CLI::App& app);
Command addSearchCommand(CLI::App& app);
Command addExhaustiveCommand(CLI::App& app);
Command addLandscapeCommand(CLI::App& app);
Command addTrainTargetCommand(CLI::App& app);
Command addBenchCommand(CLI::App& app);
Command addBenchLearnersCommand(CLI::App& app);
Command addBenchEnvCommand(CLI::App& app);
Command addRunsCommand(CLI::App& app);
Command addScreenCommand(CLI::App& app);
Command addExamplesCommand(CLI::App& app);

// The experiment file a command was given: the path itself, or, when no such file exists and
// it is a bare name, the bundled experiment of that name (ltlens-cli examples lists them).
std::string experimentFile(const std::string& given);

// "a,b,c" -> {"a","b","c"}; InputError on an empty name.
std::vector<std::string> splitNames(const std::string& list);

} // namespace ltlens::cli
