#include "script_guard.h"

namespace ltlens::policy {

namespace {

bool isOperatorChar(char c)
{
    switch (c) {
    case '+':
    case '-':
    case '*':
    case '/':
    case '%':
    case '@':
    case '&':
    case '|':
    case '^':
    case '<':
    case '>':
    case '=':
    case '~':
    case ',':
    case '.':
        return true;
    default:
        return false;
    }
}

bool isIdentifierChar(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// "not", "and", "or" chain like operators ("not not not x" recurses in the compiler).
bool isWordOperator(std::string_view word)
{
    return word == "not" || word == "and" || word == "or" || word == "if" || word == "else";
}

std::string at(std::string_view name, int line)
{
    return std::string(name) + " line " + std::to_string(line);
}

} // namespace

// Brackets and operators are counted everywhere, string literals included: a quote cannot then
// hide code from the count, and a real policy has no string with dozens of brackets.
std::optional<std::string> scriptSourceProblem(std::string_view name, std::string_view source,
                                               const ScriptSourceLimits& limits)
{
    int line = 1, depth = 0, operators = 0, indent = 0;
    bool atLineStart = true;
    for (std::size_t i = 0; i < source.size(); ++i) {
        const char c = source[i];
        if (c == '\n') {
            ++line;
            atLineStart = true;
            indent = 0;
            if (depth == 0)
                operators = 0; // inside brackets a statement goes on over lines
            continue;
        }
        if (atLineStart && (c == ' ' || c == '\t')) {
            if (++indent > limits.maxIndentColumns)
                return at(name, line) + ": indented deeper than " +
                       std::to_string(limits.maxIndentColumns) + " columns";
            continue;
        }
        atLineStart = false;
        if (c == '(' || c == '[' || c == '{') {
            if (++depth > limits.maxBracketDepth)
                return at(name, line) + ": brackets nested deeper than " +
                       std::to_string(limits.maxBracketDepth) + " levels";
        } else if (c == ')' || c == ']' || c == '}') {
            depth = depth > 0 ? depth - 1 : 0;
        } else if (isOperatorChar(c)) {
            ++operators;
        } else if (isIdentifierChar(c) && (i == 0 || !isIdentifierChar(source[i - 1]))) {
            std::size_t end = i;
            while (end < source.size() && isIdentifierChar(source[end]))
                ++end;
            const std::string_view word = source.substr(i, end - i);
            if (word == "__setstate__")
                return at(name, line) +
                       ": defines __setstate__, code that would run while the file loads";
            if (isWordOperator(word))
                ++operators;
            i = end - 1;
        }
        if (operators > limits.maxOperatorsPerStatement)
            return at(name, line) + ": a statement with more than " +
                   std::to_string(limits.maxOperatorsPerStatement) + " operators";
    }
    return std::nullopt;
}

} // namespace ltlens::policy
