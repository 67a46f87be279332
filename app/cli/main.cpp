// ltlens-cli: the headless front end. Exit status 0 on success, 2 on bad input (one line on
// stderr naming the file, field, line or column), 1 on an internal error.
#include "commands.h"
#include "exec/allocator.h"
#include "logic/parser.h"
#include "ltlens/version.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <iostream>
#include <vector>

int main(int argc, char** argv)
{
    ltlens::exec::tuneAllocator();
    // Before any thread exists, so that every thread inherits the blocked signals.
    ltlens::cli::installStopSignals();
    CLI::App app{"ltlens-cli: explain a reinforcement-learning policy as F(phi_F) & G(phi_G)"};
    app.name("ltlens-cli");
    app.set_version_flag("--version", std::string("ltlens-cli ") + ltlens::kVersion);
    app.require_subcommand(1);
    const std::vector<ltlens::cli::Command> commands = {
        ltlens::cli::addSpaceCommand(app),         ltlens::cli::addCanonCommand(app),
        ltlens::cli::addTrainTargetCommand(app),   ltlens::cli::addEvaluateCommand(app),
        ltlens::cli::addSearchCommand(app),        ltlens::cli::addExhaustiveCommand(app),
        ltlens::cli::addLandscapeCommand(app),     ltlens::cli::addBenchCommand(app),
        ltlens::cli::addBenchLearnersCommand(app), ltlens::cli::addRunsCommand(app),
        ltlens::cli::addBenchEnvCommand(app),      ltlens::cli::addScreenCommand(app),
        ltlens::cli::addExamplesCommand(app),
    };

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "ltlens-cli: " << e.what() << " (see ltlens-cli --help)\n";
        return 2;
    }

    try {
        for (const auto& c : commands)
            if (c.app->parsed())
                return c.run();
        std::cerr << "ltlens-cli: no command given (see ltlens-cli --help)\n";
        return 2;
    } catch (const ltlens::logic::ParseError& e) {
        std::cerr << "ltlens-cli: formula: " << e.what() << "\n";
        return 2;
    } catch (const ltlens::Cancelled&) {
        std::cerr << "ltlens-cli: stopped\n";
        const int sig = ltlens::cli::stopSignal();
        return sig ? 128 + sig : 130;
    } catch (const ltlens::InputError& e) {
        std::cerr << "ltlens-cli: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "ltlens-cli: internal error: " << e.what() << "\n";
        return 1;
    }
}
