#include "commands.h"
#include "experiment/experiment.h"
#include "logic/printers.h"
#include "logic/space.h"
#include "util/errors.h"

#include <iostream>

namespace ltlens::cli {

std::vector<std::string> splitNames(const std::string& list)
{
    std::vector<std::string> names;
    size_t start = 0;
    while (true) {
        const size_t comma = list.find(',', start);
        std::string name =
            list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        if (name.empty())
            throw InputError("--predicates '" + list + "': empty predicate name");
        names.push_back(std::move(name));
        if (comma == std::string::npos)
            return names;
        start = comma + 1;
    }
}

Command addSpaceCommand(CLI::App& app)
{
    struct Options {
        std::string experiment;
        std::string predicates;
        bool clauses = false;
        bool noClauses = false;
        bool unused = false;
        bool list = false;
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("space", "Count (and list) the explanations of a space");
    cmd->add_option("experiment", o->experiment, "experiment file (.json)");
    cmd->add_option("--predicates", o->predicates,
                    "comma-separated predicate names instead of an experiment");
    auto* cl =
        cmd->add_flag("--clauses", o->clauses,
                      "two-clause CNF/DNF parts (default unless the experiment says otherwise)");
    cmd->add_flag("--no-clauses", o->noClauses, "one clause per part (clause bits fixed to 0)")
        ->excludes(cl);
    cmd->add_flag("--unused", o->unused, "allow predicates that are in neither part");
    cmd->add_flag("--list", o->list, "list every canonical class");
    return {cmd, [o]() {
                if (o->experiment.empty() == o->predicates.empty())
                    throw InputError(
                        "space: give an experiment file or --predicates, not both or neither");
                logic::PredicateSet predicates;
                logic::SpaceOptions options;
                if (!o->experiment.empty()) {
                    const Experiment ex = loadExperiment(experimentFile(o->experiment));
                    predicates = ex.predicates;
                    options = ex.spaceOptions();
                } else {
                    predicates = logic::PredicateSet::fromNames(splitNames(o->predicates));
                    options.predicateCount = predicates.size();
                }
                if (o->clauses)
                    options.clauses = true;
                if (o->noClauses)
                    options.clauses = false;
                if (o->unused)
                    options.unusedPredicates = true;
                const logic::ExplanationSpace space(options, predicates.names());
                std::string names;
                for (const auto& n : predicates.names())
                    names += (names.empty() ? "" : ", ") + n;
                std::cout << "predicates: " << predicates.size() << " (" << names << ")\n"
                          << "clauses: " << (options.clauses ? "yes" : "no") << "\n"
                          << "unused predicates: " << (options.unusedPredicates ? "allowed" : "no")
                          << "\n"
                          << "bits: " << options.bitCount() << "\n"
                          << "valid bit vectors: " << space.bitVectorCount() << "\n"
                          << "strings: " << space.stringCount() << "\n"
                          << "classes: " << space.classCount() << "\n";
                if (o->list) {
                    std::cout << "\n#\tcanonical\tbit_vectors\tstrings\tunicode\n";
                    int k = 0;
                    for (const auto& c : space.classes())
                        std::cout << ++k << '\t' << logic::toReference(c.canonical, space.names())
                                  << '\t' << c.bitVectors << '\t' << c.referenceStrings << '\t'
                                  << logic::toUnicode(c.canonical, space.names()) << '\n';
                }
                return 0;
            }};
}

} // namespace ltlens::cli
