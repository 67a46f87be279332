#include "formula.h"

#include "explanation.h"

#include <algorithm>
#include <array>
#include <limits>

namespace ltlens::logic {

Formula Formula::negation(Formula f)
{
    return {Kind::Not, -1, {std::move(f)}};
}

Formula Formula::conjunction(std::vector<Formula> fs)
{
    if (fs.size() == 1)
        return std::move(fs.front());
    return {Kind::And, -1, std::move(fs)};
}

Formula Formula::disjunction(std::vector<Formula> fs)
{
    if (fs.size() == 1)
        return std::move(fs.front());
    return {Kind::Or, -1, std::move(fs)};
}

double robustness(const Formula& f, std::span<const double> rho)
{
    constexpr double inf = std::numeric_limits<double>::infinity();
    switch (f.kind) {
    case Formula::Kind::True:
        return inf;
    case Formula::Kind::False:
        return -inf;
    case Formula::Kind::Atom:
        return rho[static_cast<size_t>(f.atom)];
    case Formula::Kind::Not:
        return -robustness(f.children.front(), rho);
    case Formula::Kind::And: {
        double v = inf;
        for (const auto& c : f.children)
            v = std::min(v, robustness(c, rho));
        return v;
    }
    case Formula::Kind::Or: {
        double v = -inf;
        for (const auto& c : f.children)
            v = std::max(v, robustness(c, rho));
        return v;
    }
    }
    return 0.0;
}

Formula partFormula(const Explanation& e, Part p)
{
    const bool cnf = e.form(p) == NormalForm::Cnf;
    std::array<std::vector<Formula>, 2> clauses;
    for (int i = 0; i < e.predicateCount(); ++i) {
        if (e.part(i) != p)
            continue;
        Formula lit = Formula::atomic(i);
        if (e.negated(i))
            lit = Formula::negation(std::move(lit));
        clauses[static_cast<size_t>(e.clause(i))].push_back(std::move(lit));
    }
    std::vector<Formula> outer;
    for (auto& c : clauses) {
        if (c.empty())
            continue;
        outer.push_back(cnf ? Formula::disjunction(std::move(c)) : Formula::conjunction(std::move(c)));
    }
    if (outer.empty())
        return cnf ? Formula::truth() : Formula::falsity();
    return cnf ? Formula::conjunction(std::move(outer)) : Formula::disjunction(std::move(outer));
}

double partRobustness(const Explanation& e, Part p, std::span<const double> rho)
{
    constexpr double inf = std::numeric_limits<double>::infinity();
    const bool cnf = e.form(p) == NormalForm::Cnf;
    std::array<double, 2> clause{cnf ? -inf : inf, cnf ? -inf : inf};
    std::array<bool, 2> present{false, false};
    for (int i = 0; i < e.predicateCount(); ++i) {
        if (e.part(i) != p)
            continue;
        const double lit = e.negated(i) ? -rho[static_cast<size_t>(i)] : rho[static_cast<size_t>(i)];
        const auto c = static_cast<size_t>(e.clause(i));
        present[c] = true;
        clause[c] = cnf ? std::max(clause[c], lit) : std::min(clause[c], lit);
    }
    double v = cnf ? inf : -inf;
    for (size_t c = 0; c < 2; ++c)
        if (present[c])
            v = cnf ? std::min(v, clause[c]) : std::max(v, clause[c]);
    return v;
}

namespace {

void appendAscii(const Formula& f, const std::vector<std::string>& names, std::string& out, bool nested)
{
    switch (f.kind) {
    case Formula::Kind::True:
        out += "true";
        return;
    case Formula::Kind::False:
        out += "false";
        return;
    case Formula::Kind::Atom:
        out += names[static_cast<size_t>(f.atom)];
        return;
    case Formula::Kind::Not: {
        out += '!';
        const auto& c = f.children.front();
        const bool simple = c.kind == Formula::Kind::Atom || c.kind == Formula::Kind::Not;
        if (!simple)
            out += '(';
        appendAscii(c, names, out, false);
        if (!simple)
            out += ')';
        return;
    }
    case Formula::Kind::And:
    case Formula::Kind::Or: {
        const char op = f.kind == Formula::Kind::And ? '&' : '|';
        if (nested)
            out += '(';
        for (size_t k = 0; k < f.children.size(); ++k) {
            if (k > 0)
                out += op;
            appendAscii(f.children[k], names, out, true);
        }
        if (nested)
            out += ')';
        return;
    }
    }
}

} // namespace

std::string toAscii(const Formula& f, const std::vector<std::string>& names)
{
    std::string out;
    appendAscii(f, names, out, false);
    return out;
}

} // namespace ltlens::logic
