#include "commands.h"
#include "logic/parser.h"
#include "logic/printers.h"
#include "util/errors.h"

#include <iostream>

namespace ltlens::cli {

Command addCanonCommand(CLI::App& app)
{
    struct Options {
        std::string spec;
        std::string predicates;
        std::string format = "ascii";
    };
    auto o = std::make_shared<Options>();
    auto* cmd = app.add_subcommand("canon", "Print the canonical form of a formula (one line)");
    cmd->add_option("spec", o->spec, "formula, e.g. \"F(a & !b) & G(!c | d)\"")->required();
    cmd->add_option("--predicates", o->predicates,
                    "predicate order (comma-separated); default: the spec's names, sorted");
    cmd->add_option("--format", o->format,
                    "ascii (reference format), unicode, latex, english, key, bits")
        ->check(CLI::IsMember({"ascii", "unicode", "latex", "english", "key", "bits"}));
    return {cmd, [o]() {
                const std::vector<std::string> names = o->predicates.empty()
                                                           ? logic::predicateNamesIn(o->spec)
                                                           : splitNames(o->predicates);
                const logic::PredicateSet predicates = logic::PredicateSet::fromNames(names);
                const logic::Explanation e =
                    logic::canonicalize(logic::parseExplanation(o->spec, predicates));
                logic::SpaceOptions options{predicates.size(), true, true};
                if (o->format == "ascii")
                    std::cout << logic::toReference(e, names) << '\n';
                else if (o->format == "unicode")
                    std::cout << logic::toUnicode(e, names) << '\n';
                else if (o->format == "latex")
                    std::cout << logic::toLatex(e, names) << '\n';
                else if (o->format == "english")
                    std::cout << logic::toEnglish(e, predicates) << '\n';
                else if (o->format == "key")
                    std::cout << logic::canonicalKey(e).toHex() << '\n';
                else
                    std::cout << logic::toBitString(logic::encode(e, options)) << '\n';
                return 0;
            }};
}

} // namespace ltlens::cli
