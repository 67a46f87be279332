#include "printers.h"

namespace ltlens::logic {

std::vector<std::vector<int>> clausesOf(const Explanation& e, Part p)
{
    std::vector<std::vector<int>> clauses(2);
    for (int i = 0; i < e.predicateCount(); ++i)
        if (e.part(i) == p)
            clauses[static_cast<size_t>(e.clause(i))].push_back(i);
    std::erase_if(clauses, [](const auto& c) { return c.empty(); });
    return clauses;
}

namespace {

struct Style {
    std::string notOp;
    std::string andOp;
    std::string orOp;
    bool parenthesiseUnitClauses; // the reference prints (a)&(b); the math styles print a ∧ b
};

template <typename NameFn>
std::string renderPart(const Explanation& e, Part p, const Style& style, NameFn&& name)
{
    const bool cnf = e.form(p) == NormalForm::Cnf;
    const std::string& inner = cnf ? style.orOp : style.andOp;
    const std::string& outer = cnf ? style.andOp : style.orOp;
    const auto clauses = clausesOf(e, p);
    auto renderClause = [&](const std::vector<int>& clause) {
        std::string s;
        for (size_t k = 0; k < clause.size(); ++k) {
            if (k > 0)
                s += inner;
            if (e.negated(clause[k]))
                s += style.notOp;
            s += name(clause[k]);
        }
        return s;
    };
    if (clauses.size() == 1)
        return renderClause(clauses.front());
    std::string s;
    for (size_t k = 0; k < clauses.size(); ++k) {
        if (k > 0)
            s += outer;
        const bool paren = style.parenthesiseUnitClauses || clauses[k].size() > 1;
        s += paren ? "(" + renderClause(clauses[k]) + ")" : renderClause(clauses[k]);
    }
    return s;
}

std::string unicodeName(const std::string& name)
{
    if (name.rfind("psi", 0) == 0)
        return "ψ" + name.substr(3);
    return name;
}

std::string latexEscape(const std::string& s)
{
    std::string out;
    for (char c : s) {
        if (c == '_')
            out += "\\_";
        else
            out += c;
    }
    return out;
}

std::string latexName(const std::string& name)
{
    // psi_ba_rf -> \psi_{\mathrm{ba,rf}} as in the paper.
    if (name.rfind("psi_", 0) == 0 && name.size() > 4) {
        std::string sub = name.substr(4);
        for (auto& c : sub)
            if (c == '_')
                c = ',';
        return "\\psi_{\\mathrm{" + sub + "}}";
    }
    if (name == "psi")
        return "\\psi";
    return "\\mathit{" + latexEscape(name) + "}";
}

} // namespace

std::string toReference(const Explanation& e, const std::vector<std::string>& names)
{
    static const Style style{"!", "&", "|", true};
    auto name = [&](int i) { return names[static_cast<size_t>(i)]; };
    return "F(" + renderPart(e, Part::F, style, name) + ") & G(" +
           renderPart(e, Part::G, style, name) + ")";
}

std::string toUnicode(const Explanation& e, const std::vector<std::string>& names)
{
    static const Style style{"¬", " ∧ ", " ∨ ", false};
    auto name = [&](int i) { return unicodeName(names[static_cast<size_t>(i)]); };
    return "◇(" + renderPart(e, Part::F, style, name) + ") ∧ □(" +
           renderPart(e, Part::G, style, name) + ")";
}

std::string toLatex(const Explanation& e, const std::vector<std::string>& names)
{
    static const Style style{"\\neg ", " \\wedge ", " \\vee ", false};
    auto name = [&](int i) { return latexName(names[static_cast<size_t>(i)]); };
    return "\\mathcal{F}(" + renderPart(e, Part::F, style, name) + ") \\wedge \\mathcal{G}(" +
           renderPart(e, Part::G, style, name) + ")";
}

namespace {

std::string literalPhrase(const Predicate& p, bool negated)
{
    if (!p.description.empty())
        return negated ? "it is not the case that " + p.description : p.description;
    return p.name + (negated ? " does not hold" : " holds");
}

std::string joinPhrases(const std::vector<std::string>& phrases, const std::string& word)
{
    std::string s;
    for (size_t k = 0; k < phrases.size(); ++k) {
        if (k > 0)
            s += (k + 1 == phrases.size()) ? (phrases.size() > 2 ? ", " : " ") + word + " " : ", ";
        s += phrases[k];
    }
    return s;
}

std::string partSentence(const Explanation& e, Part p, const PredicateSet& predicates)
{
    const bool cnf = e.form(p) == NormalForm::Cnf;
    const std::string inner = cnf ? "or" : "and";
    const std::string outer = cnf ? "and" : "or";
    const auto clauses = clausesOf(e, p);
    std::vector<std::string> clausePhrases;
    for (const auto& clause : clauses) {
        std::vector<std::string> lits;
        for (int i : clause)
            lits.push_back(literalPhrase(predicates[i], e.negated(i)));
        std::string phrase = joinPhrases(lits, inner);
        if (lits.size() > 1 && (cnf || clauses.size() > 1))
            phrase = (cnf ? "either " : "both ") + phrase;
        clausePhrases.push_back(phrase);
    }
    if (clausePhrases.size() == 1)
        return clausePhrases.front();
    return clausePhrases[0] + ", " + outer + " " + clausePhrases[1];
}

} // namespace

std::string toEnglish(const Explanation& e, const PredicateSet& predicates)
{
    return "Eventually, " + partSentence(e, Part::F, predicates) + ". Globally, " +
           partSentence(e, Part::G, predicates) + ".";
}

} // namespace ltlens::logic
