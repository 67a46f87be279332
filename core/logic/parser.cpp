#include "parser.h"

#include <algorithm>
#include <array>
#include <optional>

namespace ltlens::logic {

ParseError::ParseError(const std::string& message, int column)
    : std::runtime_error(column > 0 ? "column " + std::to_string(column) + ": " + message : message)
    , m_column(column)
    , m_detail(message)
{
}

namespace {

// Every recursive step of the parser (a parenthesis, a temporal part) goes one level deeper; the
// limit keeps the call stack and the syntax tree's destructor far from the thread's stack size
// (a formula nested 15,000 deep crashed the process). Real explanations nest a few levels.
constexpr int kMaxNesting = 256;

enum class Tok { Ident, LParen, RParen, Not, And, Or, Eventually, Globally, End };

struct Token {
    Tok kind;
    std::string text;
    int column;
};

std::string describe(const Token& t)
{
    switch (t.kind) {
    case Tok::End:
        return "the end of the formula";
    case Tok::Ident:
        return "'" + t.text + "'";
    default:
        return "'" + t.text + "'";
    }
}

// Decodes one UTF-8 code point at `pos`; returns it and advances pos. Invalid bytes give U+FFFD.
char32_t nextCodePoint(std::string_view s, size_t& pos)
{
    const auto b0 = static_cast<unsigned char>(s[pos]);
    int len = 1;
    char32_t cp = b0;
    if (b0 >= 0xF0) {
        len = 4;
        cp = b0 & 0x07U;
    } else if (b0 >= 0xE0) {
        len = 3;
        cp = b0 & 0x0FU;
    } else if (b0 >= 0xC0) {
        len = 2;
        cp = b0 & 0x1FU;
    } else if (b0 >= 0x80) {
        ++pos;
        return U'\uFFFD';
    }
    if (pos + static_cast<size_t>(len) > s.size()) {
        pos = s.size();
        return U'\uFFFD';
    }
    for (int k = 1; k < len; ++k)
        cp = (cp << 6) | (static_cast<unsigned char>(s[pos + static_cast<size_t>(k)]) & 0x3FU);
    pos += static_cast<size_t>(len);
    return cp;
}

bool isIdentStart(char32_t c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == U'ψ';
}
bool isIdentPart(char32_t c)
{
    return isIdentStart(c) || (c >= '0' && c <= '9');
}

std::string encodeUtf8(char32_t c)
{
    std::string out;
    if (c < 0x80) {
        out += static_cast<char>(c);
    } else if (c < 0x800) {
        out += static_cast<char>(0xC0 | (c >> 6));
        out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
        out += static_cast<char>(0xE0 | (c >> 12));
        out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
        out += static_cast<char>(0xF0 | (c >> 18));
        out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (c & 0x3F));
    }
    return out;
}

std::vector<Token> tokenize(std::string_view s)
{
    std::vector<Token> tokens;
    size_t pos = 0;
    int column = 0;
    while (pos < s.size()) {
        const size_t start = pos;
        const char32_t c = nextCodePoint(s, pos);
        ++column;
        const int tokColumn = column;
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r')
            continue;
        auto symbol = [&](Tok k, std::string text) { tokens.push_back({k, std::move(text), tokColumn}); };
        switch (c) {
        case '(':
            symbol(Tok::LParen, "(");
            continue;
        case ')':
            symbol(Tok::RParen, ")");
            continue;
        case '!':
        case '~':
        case U'¬':
            symbol(Tok::Not, std::string(s.substr(start, pos - start)));
            continue;
        case '&':
        case '|': {
            std::string text(1, static_cast<char>(c));
            if (pos < s.size() && static_cast<char32_t>(s[pos]) == c) {
                ++pos;
                ++column;
                text += static_cast<char>(c);
            }
            symbol(c == '&' ? Tok::And : Tok::Or, text);
            continue;
        }
        case U'∧':
            symbol(Tok::And, "∧");
            continue;
        case U'∨':
            symbol(Tok::Or, "∨");
            continue;
        case U'◇':
            symbol(Tok::Eventually, "◇");
            continue;
        case U'□':
            symbol(Tok::Globally, "□");
            continue;
        default:
            break;
        }
        if (!isIdentStart(c))
            throw ParseError("unexpected character '" + encodeUtf8(c) + "'", tokColumn);
        std::string name = c == U'ψ' ? "psi" : encodeUtf8(c);
        while (pos < s.size()) {
            size_t look = pos;
            const char32_t d = nextCodePoint(s, look);
            if (!isIdentPart(d))
                break;
            name += d == U'ψ' ? "psi" : encodeUtf8(d);
            pos = look;
            ++column;
        }
        if (name == "F")
            symbol(Tok::Eventually, name);
        else if (name == "G")
            symbol(Tok::Globally, name);
        else if (name == "not")
            symbol(Tok::Not, name);
        else if (name == "and")
            symbol(Tok::And, name);
        else if (name == "or")
            symbol(Tok::Or, name);
        else
            symbol(Tok::Ident, name);
    }
    tokens.push_back({Tok::End, "", column + 1});
    return tokens;
}

bool isLiteral(const Formula& f);

class Parser {
public:
    explicit Parser(std::vector<Token> tokens)
        : m_tokens(std::move(tokens))
    {
    }

    ParsedSpec parse()
    {
        std::optional<Formula> f;
        std::optional<Formula> g;
        for (int k = 0; k < 2; ++k) {
            if (k == 1)
                expect(Tok::And, "'&' between the two temporal parts");
            auto [isF, column, body] = temporalTerm();
            auto& slot = isF ? f : g;
            if (slot)
                throw ParseError(std::string(isF ? "F" : "G") + " appears twice; an explanation has one F(...) and one G(...)", column);
            slot = std::move(body);
            (isF ? m_spec.fColumn : m_spec.gColumn) = column;
        }
        if (peek().kind != Tok::End)
            throw ParseError("unexpected " + describe(peek()) + " after the formula", peek().column);
        m_spec.f = std::move(*f);
        m_spec.g = std::move(*g);
        return std::move(m_spec);
    }

private:
    struct Temporal {
        bool isF;
        int column;
        Formula body;
    };

    const Token& peek(size_t ahead = 0) const
    {
        return m_tokens[std::min(m_pos + ahead, m_tokens.size() - 1)];
    }
    Token take() { return m_tokens[std::min(m_pos++, m_tokens.size() - 1)]; }
    void expect(Tok kind, const std::string& what)
    {
        if (peek().kind != kind)
            throw ParseError("expected " + what + " but found " + describe(peek()), peek().column);
        take();
    }

    // Counts one level of nesting for as long as it lives.
    class Nesting {
    public:
        explicit Nesting(Parser& p)
            : m_parser(p)
        {
            if (++m_parser.m_depth > kMaxNesting)
                throw ParseError("the formula nests deeper than " + std::to_string(kMaxNesting) +
                                     " levels",
                                 m_parser.peek().column);
        }
        ~Nesting() { --m_parser.m_depth; }
        Nesting(const Nesting&) = delete;
        Nesting& operator=(const Nesting&) = delete;

    private:
        Parser& m_parser;
    };

    Temporal temporalTerm()
    {
        const Nesting level(*this);
        if (peek().kind == Tok::LParen &&
            (peek(1).kind == Tok::Eventually || peek(1).kind == Tok::Globally)) {
            take();
            Temporal t = temporalTerm();
            expect(Tok::RParen, "')'");
            return t;
        }
        const Token op = take();
        if (op.kind != Tok::Eventually && op.kind != Tok::Globally)
            throw ParseError("expected F(...) or G(...) but found " + describe(op), op.column);
        expect(Tok::LParen, "'(' after " + op.text);
        Formula body = orExpr();
        expect(Tok::RParen, "')' closing " + op.text + "(");
        return {op.kind == Tok::Eventually, op.column, std::move(body)};
    }

    Formula orExpr()
    {
        std::vector<Formula> terms;
        terms.push_back(andExpr());
        while (peek().kind == Tok::Or) {
            take();
            terms.push_back(andExpr());
        }
        return Formula::disjunction(std::move(terms));
    }

    Formula andExpr()
    {
        std::vector<Formula> terms;
        terms.push_back(unary());
        // Inside a part, '&' always binds; the '&' between F(...) and G(...) is outside it.
        while (peek().kind == Tok::And) {
            take();
            terms.push_back(unary());
        }
        return Formula::conjunction(std::move(terms));
    }

    Formula unary()
    {
        // A run of negations is read in one loop, not one call each (100,000 '!' overflowed
        // the stack), and kept as one or two: '!!a' stays a double negation, so that the
        // clause shape of what it negates is read exactly as before.
        int negations = 0;
        while (peek().kind == Tok::Not) {
            take();
            ++negations;
        }
        if (negations > 0) {
            Formula operand = unary();
            return negations % 2 == 1 ? Formula::negation(std::move(operand))
                                      : Formula::negation(Formula::negation(std::move(operand)));
        }
        const Token t = take();
        switch (t.kind) {
        case Tok::LParen: {
            const Nesting level(*this);
            Formula inner = orExpr();
            expect(Tok::RParen, "')'");
            // A parenthesised literal is kept as a one-child conjunction: "(a)&(b)" in the
            // reference format means two unit clauses, and keeping that keeps the bit vector.
            if (isLiteral(inner))
                return Formula{Formula::Kind::And, -1, {std::move(inner)}};
            return inner;
        }
        case Tok::Ident:
            return Formula::atomic(internName(t));
        case Tok::Eventually:
        case Tok::Globally:
            throw ParseError("temporal operators cannot be nested inside F(...) or G(...)", t.column);
        default:
            throw ParseError("expected a predicate, '!' or '(' but found " + describe(t), t.column);
        }
    }

    int internName(const Token& t)
    {
        auto it = std::find(m_spec.names.begin(), m_spec.names.end(), t.text);
        int index = static_cast<int>(it - m_spec.names.begin());
        if (it == m_spec.names.end())
            m_spec.names.push_back(t.text);
        m_spec.occurrences.push_back({index, t.column});
        return index;
    }

    std::vector<Token> m_tokens;
    size_t m_pos = 0;
    int m_depth = 0;
    ParsedSpec m_spec;
};

// Negation normal form with flattened and/or.
Formula normalise(const Formula& f, bool negate)
{
    switch (f.kind) {
    case Formula::Kind::Atom:
        return negate ? Formula::negation(f) : f;
    case Formula::Kind::Not:
        return normalise(f.children.front(), !negate);
    case Formula::Kind::And:
    case Formula::Kind::Or: {
        const bool isAnd = (f.kind == Formula::Kind::And) != negate;
        std::vector<Formula> children;
        for (const auto& c : f.children) {
            Formula n = normalise(c, negate);
            const auto kind = isAnd ? Formula::Kind::And : Formula::Kind::Or;
            if (n.kind == kind)
                for (auto& g : n.children)
                    children.push_back(std::move(g));
            else
                children.push_back(std::move(n));
        }
        return isAnd ? Formula::conjunction(std::move(children)) : Formula::disjunction(std::move(children));
    }
    case Formula::Kind::True:
    case Formula::Kind::False:
        return negate ? (f.kind == Formula::Kind::True ? Formula::falsity() : Formula::truth()) : f;
    }
    return f;
}

bool isLiteral(const Formula& f)
{
    return f.kind == Formula::Kind::Atom ||
           (f.kind == Formula::Kind::Not && f.children.front().kind == Formula::Kind::Atom);
}

struct Literal {
    int name;
    bool negated;
};

Literal literalOf(const Formula& f)
{
    return f.kind == Formula::Kind::Atom ? Literal{f.atom, false} : Literal{f.children.front().atom, true};
}

// A part as clauses of literals plus its normal form.
struct PartShape {
    NormalForm form = NormalForm::Cnf;
    std::vector<std::vector<Literal>> clauses;
};

bool isGroupedLiteral(const Formula& f)
{
    return f.kind == Formula::Kind::And && f.children.size() == 1 && isLiteral(f.children.front());
}

PartShape shapeOf(const Formula& raw, const char* partName, int column)
{
    PartShape shape;
    if ((raw.kind == Formula::Kind::And || raw.kind == Formula::Kind::Or) && raw.children.size() == 2 &&
        isGroupedLiteral(raw.children[0]) && isGroupedLiteral(raw.children[1])) {
        shape.form = raw.kind == Formula::Kind::And ? NormalForm::Cnf : NormalForm::Dnf;
        shape.clauses = {{literalOf(raw.children[0].children.front())},
                         {literalOf(raw.children[1].children.front())}};
        return shape;
    }
    const Formula f = normalise(raw, false);
    if (isLiteral(f)) {
        shape.clauses.push_back({literalOf(f)});
        return shape;
    }
    const bool isAnd = f.kind == Formula::Kind::And;
    const bool allLiterals = std::all_of(f.children.begin(), f.children.end(), isLiteral);
    if (allLiterals) {
        // One clause: a disjunction is a CNF clause, a conjunction a DNF clause.
        shape.form = isAnd ? NormalForm::Dnf : NormalForm::Cnf;
        shape.clauses.emplace_back();
        for (const auto& c : f.children)
            shape.clauses.back().push_back(literalOf(c));
        return shape;
    }
    shape.form = isAnd ? NormalForm::Cnf : NormalForm::Dnf;
    const std::string kindName = isAnd ? "CNF" : "DNF";
    if (f.children.size() > 2)
        throw ParseError(std::string(partName) + " is a " + kindName + " with " +
                             std::to_string(f.children.size()) +
                             " clauses; explanations allow at most two",
                         column);
    for (const auto& clause : f.children) {
        shape.clauses.emplace_back();
        if (isLiteral(clause)) {
            shape.clauses.back().push_back(literalOf(clause));
            continue;
        }
        if (!std::all_of(clause.children.begin(), clause.children.end(), isLiteral))
            throw ParseError(std::string(partName) +
                                 " is not a CNF or DNF with at most two clauses (nested too deeply)",
                             column);
        for (const auto& c : clause.children)
            shape.clauses.back().push_back(literalOf(c));
    }
    return shape;
}

} // namespace

ParsedSpec parseSpec(std::string_view text)
{
    // Checked before tokenising, so a huge input costs nothing; an explanation over 31
    // predicates is a few hundred bytes.
    if (text.size() > kMaxFormulaBytes)
        throw ParseError("the formula is " + std::to_string(text.size()) +
                             " bytes long; the limit is " + std::to_string(kMaxFormulaBytes),
                         0);
    return Parser(tokenize(text)).parse();
}

std::vector<std::string> predicateNamesIn(std::string_view text)
{
    auto names = parseSpec(text).names;
    std::sort(names.begin(), names.end());
    return names;
}

Explanation parseExplanation(std::string_view text, const PredicateSet& predicates)
{
    const ParsedSpec spec = parseSpec(text);
    std::vector<int> seen(spec.names.size(), 0);
    for (const auto& occ : spec.occurrences) {
        const auto& name = spec.names[static_cast<size_t>(occ.name)];
        if (!predicates.indexOf(name)) {
            std::string known;
            for (const auto& n : predicates.names())
                known += (known.empty() ? "" : ", ") + n;
            throw ParseError("unknown predicate '" + name + "' (known: " + known + ")", occ.column);
        }
        if (seen[static_cast<size_t>(occ.name)]++ > 0)
            throw ParseError("predicate '" + name + "' occurs twice; each predicate may occur once",
                             occ.column);
    }
    if (predicates.size() > 31)
        throw ParseError("at most 31 predicates are supported", 0);
    Explanation e(predicates.size());
    for (int i = 0; i < predicates.size(); ++i)
        e.setPart(i, Part::Unused);
    const std::array<std::pair<const Formula*, Part>, 2> parts{
        std::pair{&spec.f, Part::F}, std::pair{&spec.g, Part::G}};
    for (const auto& [formula, part] : parts) {
        const int column = part == Part::F ? spec.fColumn : spec.gColumn;
        const PartShape shape = shapeOf(*formula, part == Part::F ? "phi_F" : "phi_G", column);
        e.setForm(part, shape.form);
        for (size_t c = 0; c < shape.clauses.size(); ++c) {
            for (const auto& lit : shape.clauses[c]) {
                const int index = *predicates.indexOf(spec.names[static_cast<size_t>(lit.name)]);
                e.setPart(index, part);
                e.setNegated(index, lit.negated);
                e.setClause(index, static_cast<int>(c));
            }
        }
    }
    return e;
}

} // namespace ltlens::logic
