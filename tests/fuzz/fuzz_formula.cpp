// libFuzzer target: the formula parser. Any input either parses or throws ParseError; a parsed
// formula prints in the reference format and parses back to the same formula.
#include "logic/parser.h"
#include "logic/printers.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size)
{
    static const auto predicates = ltlens::logic::PredicateSet::fromNames(
        {"psi_ba_ra", "psi_ba_rf", "psi_ba_bt", "psi_ra_bf", "a"});
    const std::string text(reinterpret_cast<const char*>(data), size);
    ltlens::logic::Explanation e;
    try {
        e = ltlens::logic::parseExplanation(text, predicates);
    } catch (const ltlens::logic::ParseError&) {
        return 0;
    }
    const std::string printed = ltlens::logic::toReference(e, predicates.names());
    const auto again = ltlens::logic::parseExplanation(printed, predicates); // must not throw
    if (ltlens::logic::canonicalKey(again) != ltlens::logic::canonicalKey(e))
        std::abort();
    (void)ltlens::logic::toUnicode(e, predicates.names());
    (void)ltlens::logic::toLatex(e, predicates.names());
    (void)ltlens::logic::toEnglish(e, predicates);
    return 0;
}
