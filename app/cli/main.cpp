// ltlens-cli: the headless front end. Exit status 0 on success, 2 on bad input (one line on
// stderr naming the file, field, line or column), 1 on an internal error.
#include "cluster/session.h"
#include "commands.h"
#include "distributed.h"
#include "exec/allocator.h"
#include "logic/parser.h"
#include "ltlens/version.h"
#include "stop_signals.h"
#include "util/errors.h"

#include <iostream>
#include <vector>

namespace {

int runCommand(int argc, char** argv);

} // namespace

int main(int argc, char** argv)
{
    ltlens::exec::tuneAllocator();
    // Before any thread exists, so that every thread inherits the blocked signals (MPI's too).
    ltlens::cli::installStopSignals();
    try {
        ltlens::cluster::startSession(argc, argv);
    } catch (const std::exception& e) {
        std::cerr << "ltlens-cli: MPI: " << e.what() << "\n";
        return 1;
    }
    if (ltlens::cli::isWorkerRank())
        ltlens::cli::quietStopMessages();
    const int status = runCommand(argc, argv);
    // The launcher may stop the other ranks while the job ends: nothing more to say.
    ltlens::cli::quietStopMessages();
    ltlens::cluster::endSession(status);
    return status;
}

namespace {

// The commands that hand candidates to the workers of an MPI job; on a worker rank, every other
// command only waits for rank 0.
// What goes to stderr: rank 0's say; a worker's lines would repeat them (every rank has the same
// arguments), and what a worker alone meets reaches rank 0 as a message.
std::ostream& say()
{
    static std::ostream quiet(nullptr);
    return ltlens::cli::isWorkerRank() ? quiet : std::cerr;
}

bool distributedCommand(const CLI::App* command)
{
    const auto name = command->get_name();
    return name == "search" || name == "exhaustive" || name == "landscape";
}

int runCommand(int argc, char** argv)
{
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
        return ltlens::cli::isWorkerRank() ? 0 : app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return ltlens::cli::isWorkerRank() ? 0 : app.exit(e);
    } catch (const CLI::ParseError& e) {
        say() << "ltlens-cli: " << e.what() << " (see ltlens-cli --help)\n";
        return 2;
    }

    try {
        for (const auto& c : commands)
            if (c.app->parsed()) {
                if (ltlens::cli::isWorkerRank() && !distributedCommand(c.app))
                    return ltlens::cli::waitForRankZero();
                return c.run();
            }
        say() << "ltlens-cli: no command given (see ltlens-cli --help)\n";
        return 2;
    } catch (const ltlens::logic::ParseError& e) {
        say() << "ltlens-cli: formula: " << e.what() << "\n";
        return 2;
    } catch (const ltlens::Cancelled&) {
        say() << "ltlens-cli: stopped\n";
        const int sig = ltlens::cli::stopSignal();
        return sig ? 128 + sig : 130;
    } catch (const ltlens::InputError& e) {
        say() << "ltlens-cli: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        say() << "ltlens-cli: internal error: " << e.what() << "\n";
        return 1;
    }
}

} // namespace
