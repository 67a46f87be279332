#include "commands.h"
#include "experiment/experiment.h"
#include "util/errors.h"
#include "util/install_paths.h"

#include <iostream>

namespace ltlens::cli {

Command addExamplesCommand(CLI::App& app)
{
    auto* cmd = app.add_subcommand(
        "examples", "List the bundled experiments (any command takes their names: ctf_paper)");
    return {cmd, []() {
                const auto data = bundledDataDirectory();
                if (data.empty())
                    throw InputError("no bundled data found (looked for share/ltlens next to " +
                                     programDirectory().string() +
                                     "; LTLENS_DATA_DIR names another)");
                std::cout << "bundled data: " << data.string() << "\n";
                for (const auto& file : bundledExperiments()) {
                    std::string description;
                    try {
                        const Experiment ex = loadExperiment(file.string());
                        description = ex.name + ", " + ex.environment.name() + ", " +
                                      std::to_string(ex.predicates.size()) + " predicates";
                    } catch (const std::exception& e) {
                        description = std::string("cannot be read: ") + e.what();
                    }
                    std::cout << "  " << file.stem().string() << "  " << file.string() << "  ("
                              << description << ")\n";
                }
                return 0;
            }};
}

} // namespace ltlens::cli
