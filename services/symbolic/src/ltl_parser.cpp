// Tokenizer and recursive-descent parser for Spin and Spot LTL syntax (symbolic.md, Section 1).
// Precedence low to high: <-> (not chainable), -> (right), ||, &&, binary temporal U R V W M
// (not chainable: Spin reads a U b U c to the left, ltl2ba and Spot to the right), unary ! F G X.
#include "rimp/symbolic/ltl.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace rimp::symbolic {

LtlParseError::LtlParseError(std::string message, int line, int column, std::string reason,
                             std::string expected)
    : std::runtime_error(std::move(message)),
      line_(line),
      column_(column),
      reason_(std::move(reason)),
      expected_(std::move(expected)) {}

namespace {

enum class Tok {
  End, LParen, RParen, True, False, Atom, Not, And, Or, Implies, Equiv, Next, Finally, Globally,
  Until, Release, WeakUntil, StrongRelease,
};

struct Token {
  Tok kind{Tok::End};
  std::string text;  ///< as written (atom name without quotes for quoted atoms)
  std::size_t offset{0};
  std::size_t length{0};
};

const char* describe(Tok t) {
  switch (t) {
    case Tok::End: return "end of input";
    case Tok::LParen: return "'('";
    case Tok::RParen: return "')'";
    default: return nullptr;
  }
}

class Parser {
 public:
  Parser(LtlContext& ctx, std::string_view text, const ParseOptions& opt)
      : ctx_(ctx), text_(text), opt_(opt) {}

  Formula run() {
    tokenize();
    if (tokens_.front().kind == Tok::End)
      fail(tokens_.front(), "the formula is empty", "a formula");
    Formula f = equiv();
    if (peek().kind != Tok::End) {
      const Token& t = peek();
      if (t.kind == Tok::RParen)
        fail(t, "')' has no matching '('", "an operator or end of input");
      fail(t, "unexpected " + quoted(t) + " after a complete formula",
           "a binary operator (&&, ||, ->, <->, U, R, V, W, M) or end of input");
    }
    return f;
  }

 private:
  LtlContext& ctx_;
  std::string_view text_;
  const ParseOptions& opt_;
  std::vector<Token> tokens_;
  std::size_t pos_{0};
  int depth_{0};
  static constexpr int kMaxDepth = 1000;  // bounds the recursion of the parser and the translator

  struct DepthGuard {
    Parser& p;
    explicit DepthGuard(Parser& parser) : p(parser) {
      if (++p.depth_ > kMaxDepth)
        p.fail(p.peek(), "the formula is nested more than " + std::to_string(kMaxDepth) + " levels deep",
               "a flatter formula");
    }
    ~DepthGuard() { --p.depth_; }
  };

  // ---- errors --------------------------------------------------------------------------------
  void lineCol(std::size_t offset, int& line, int& col, std::size_t& line_start) const {
    line = 1;
    line_start = 0;
    for (std::size_t i = 0; i < offset && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    col = static_cast<int>(offset - line_start) + 1;
  }

  [[noreturn]] void failAt(std::size_t offset, std::size_t length, const std::string& reason,
                           const std::string& expected) const {
    int line, col;
    std::size_t ls;
    lineCol(offset, line, col, ls);
    std::size_t le = text_.find('\n', ls);
    if (le == std::string_view::npos) le = text_.size();
    std::ostringstream m;
    m << opt_.source << ":" << line << ":" << col << ": error: " << reason;
    if (!expected.empty()) m << "; expected " << expected;
    m << "\n  " << text_.substr(ls, le - ls) << "\n  " << std::string(static_cast<std::size_t>(col - 1), ' ')
      << std::string(std::max<std::size_t>(1, std::min(length, le > offset ? le - offset : 1)), '^');
    throw LtlParseError(m.str(), line, col, reason, expected);
  }
  [[noreturn]] void fail(const Token& t, const std::string& reason, const std::string& expected) const {
    failAt(t.offset, t.length, reason, expected);
  }

  std::string quoted(const Token& t) const {
    if (const char* d = describe(t.kind)) return d;
    return "'" + std::string(text_.substr(t.offset, t.length)) + "'";
  }

  // ---- lexer ---------------------------------------------------------------------------------
  void push(Tok k, std::size_t off, std::size_t len, std::string s = {}) {
    tokens_.push_back(Token{k, std::move(s), off, len});
  }

  void tokenize() {
    std::size_t i = 0, n = text_.size();
    auto at = [&](std::size_t j) -> char { return j < n ? text_[j] : '\0'; };
    while (i < n) {
      char c = text_[i];
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
        continue;
      }
      std::size_t s = i;
      auto two = [&](const char* op) { return at(i) == op[0] && at(i + 1) == op[1]; };
      if (c == '(') { push(Tok::LParen, s, 1); ++i; continue; }
      if (c == ')') { push(Tok::RParen, s, 1); ++i; continue; }
      if (two("[]")) { push(Tok::Globally, s, 2); i += 2; continue; }
      if (at(i) == '<' && at(i + 1) == '-' && at(i + 2) == '>') { push(Tok::Equiv, s, 3); i += 3; continue; }
      if (at(i) == '<' && at(i + 1) == '=' && at(i + 2) == '>') { push(Tok::Equiv, s, 3); i += 3; continue; }
      if (two("<>")) { push(Tok::Finally, s, 2); i += 2; continue; }
      if (two("->") || two("=>")) { push(Tok::Implies, s, 2); i += 2; continue; }
      if (two("&&") || two("/\\")) { push(Tok::And, s, 2); i += 2; continue; }
      if (two("||") || two("\\/")) { push(Tok::Or, s, 2); i += 2; continue; }
      if (c == '&') { push(Tok::And, s, 1); ++i; continue; }
      if (c == '|') { push(Tok::Or, s, 1); ++i; continue; }
      if (c == '!' || c == '~') { push(Tok::Not, s, 1); ++i; continue; }
      if (c == '[') failAt(s, 1, "unexpected '['", "'[]' (always)");
      if (c == '<') failAt(s, 1, "unexpected '<'", "'<>' (eventually), '<->' or '<=>' (equivalence)");
      if (c == '-') failAt(s, 1, "unexpected '-'", "'->' (implication)");
      if (c == '=') failAt(s, 1, "unexpected '='", "'=>' (implication)");
      if (c == '/') failAt(s, 1, "unexpected '/'", "'/\\' (and)");
      if (c == '\\') failAt(s, 1, "unexpected '\\'", "'\\/' (or)");
      if (c == '"') {
        std::size_t j = i + 1;
        while (j < n && text_[j] != '"' && text_[j] != '\n') ++j;
        if (j >= n || text_[j] != '"') failAt(s, j - s, "unterminated quoted atom", "a closing '\"'");
        if (j == i + 1) failAt(s, 2, "empty quoted atom", "an atom name between the quotes");
        push(Tok::Atom, s, j + 1 - s, std::string(text_.substr(i + 1, j - i - 1)));
        i = j + 1;
        continue;
      }
      if (c == '1' || c == '0') {
        if (std::isalnum(static_cast<unsigned char>(at(i + 1))) || at(i + 1) == '_')
          failAt(s, 1, "unexpected number", "'0', '1' or an atom starting with a lowercase letter or '_'");
        push(c == '1' ? Tok::True : Tok::False, s, 1);
        ++i;
        continue;
      }
      if (std::isupper(static_cast<unsigned char>(c))) {
        Tok k;
        switch (c) {
          case 'F': k = Tok::Finally; break;
          case 'G': k = Tok::Globally; break;
          case 'X': k = Tok::Next; break;
          case 'U': k = Tok::Until; break;
          case 'R': case 'V': k = Tok::Release; break;
          case 'W': k = Tok::WeakUntil; break;
          case 'M': k = Tok::StrongRelease; break;
          default:
            failAt(s, 1, std::string("unexpected '") + c + "'",
                   "an operator (F G X U R V W M are the only uppercase letters) or an atom starting "
                   "with a lowercase letter or '_'");
        }
        push(k, s, 1);
        ++i;
        continue;
      }
      if (std::islower(static_cast<unsigned char>(c)) || c == '_') {
        std::size_t j = i;
        while (j < n && (std::islower(static_cast<unsigned char>(text_[j])) ||
                         std::isdigit(static_cast<unsigned char>(text_[j])) || text_[j] == '_'))
          ++j;
        std::string word(text_.substr(i, j - i));
        if (word == "true") push(Tok::True, s, j - s);
        else if (word == "false") push(Tok::False, s, j - s);
        else push(Tok::Atom, s, j - s, word);
        i = j;
        continue;
      }
      if (std::isdigit(static_cast<unsigned char>(c)))
        failAt(s, 1, "unexpected number", "'0', '1' or an atom starting with a lowercase letter or '_'");
      std::string shown = (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f)
                              ? "character code " + std::to_string(static_cast<unsigned char>(c))
                              : std::string("'") + c + "'";
      failAt(s, 1, "unexpected " + shown, "an atom, a constant, '(' or an operator");
    }
    push(Tok::End, n, 1);
  }

  // ---- grammar -------------------------------------------------------------------------------
  const Token& peek() const { return tokens_[pos_]; }
  const Token& take() { return tokens_[pos_++]; }

  void rejectInTask(const Token& t, const std::string& what) {
    if (opt_.mode != LtlMode::Task) return;
    if (t.kind == Tok::Next)
      fail(t, "the next operator X is not allowed in a task formula: the paper (Section II-B) excludes "
              "it, since an action takes an unknown number of steps",
           "a formula without X");
    fail(t, what +
                " is not allowed in a task formula: the paper excludes negation (footnote 1), since "
                "safety requirements such as obstacle avoidance are handled by the reactive controller, "
                "not by the formula",
         "a formula without negation");
  }

  Formula equiv() {
    Formula a = implies();
    if (peek().kind == Tok::Equiv) {
      const Token& op = take();
      rejectInTask(op, "'<->' (it contains a negation)");
      Formula b = implies();
      if (peek().kind == Tok::Equiv)
        fail(peek(), "'<->' is not chainable", "parentheses, as in (a <-> b) <-> c");
      return ctx_.binary(LtlOp::Equiv, a, b);
    }
    return a;
  }

  Formula implies() {
    DepthGuard guard(*this);
    Formula a = disjunction();
    if (peek().kind == Tok::Implies) {
      const Token& op = take();
      rejectInTask(op, "'->' (a -> b is !a || b)");
      Formula b = implies();  // right associative
      return ctx_.binary(LtlOp::Implies, a, b);
    }
    return a;
  }

  Formula disjunction() {
    std::vector<Formula> kids{conjunction()};
    while (peek().kind == Tok::Or) {
      take();
      kids.push_back(conjunction());
    }
    return kids.size() == 1 ? kids[0] : ctx_.disj(std::move(kids));
  }

  Formula conjunction() {
    std::vector<Formula> kids{temporal()};
    while (peek().kind == Tok::And) {
      take();
      kids.push_back(temporal());
    }
    return kids.size() == 1 ? kids[0] : ctx_.conj(std::move(kids));
  }

  static bool isBinaryTemporal(Tok k) {
    return k == Tok::Until || k == Tok::Release || k == Tok::WeakUntil || k == Tok::StrongRelease;
  }

  Formula temporal() {
    Formula a = unary();
    if (!isBinaryTemporal(peek().kind)) return a;
    const Token& op = take();
    Formula b = unary();
    if (isBinaryTemporal(peek().kind))
      fail(peek(),
           "ambiguous chain '" + std::string(text_.substr(op.offset, op.length)) + " ... " +
               std::string(text_.substr(peek().offset, peek().length)) +
               "': Spin reads it to the left, ltl2ba and Spot to the right; add parentheses",
           "parentheses, as in (a U b) U c or a U (b U c)");
    LtlOp o = op.kind == Tok::Until ? LtlOp::Until
              : op.kind == Tok::Release ? LtlOp::Release
              : op.kind == Tok::WeakUntil ? LtlOp::WeakUntil
                                          : LtlOp::StrongRelease;
    return ctx_.binary(o, a, b);
  }

  Formula unary() {
    DepthGuard guard(*this);
    const Token& t = peek();
    switch (t.kind) {
      case Tok::Not:
        take();
        rejectInTask(t, "negation '" + std::string(text_.substr(t.offset, t.length)) + "'");
        return ctx_.negation(operand(t));
      case Tok::Next: take(); rejectInTask(t, "X"); return ctx_.unary(LtlOp::Next, operand(t));
      case Tok::Finally: take(); return ctx_.unary(LtlOp::Finally, operand(t));
      case Tok::Globally: take(); return ctx_.unary(LtlOp::Globally, operand(t));
      default: return primary();
    }
  }

  Formula operand(const Token& op) {
    if (peek().kind == Tok::End || peek().kind == Tok::RParen || isBinaryTemporal(peek().kind) ||
        peek().kind == Tok::And || peek().kind == Tok::Or || peek().kind == Tok::Implies ||
        peek().kind == Tok::Equiv)
      fail(peek(), "missing operand of " + quoted(op) + ", found " + quoted(peek()),
           "a formula (atom, true, false, '(' or a unary operator)");
    return unary();
  }

  Formula primary() {
    const Token& t = peek();
    switch (t.kind) {
      case Tok::True: take(); return ctx_.top();
      case Tok::False: take(); return ctx_.bottom();
      case Tok::Atom: take(); return atom(t);
      case Tok::LParen: {
        take();
        if (peek().kind == Tok::RParen) fail(peek(), "empty parentheses", "a formula inside '(' ')'");
        Formula f = equiv();
        if (peek().kind != Tok::RParen) {
          int line, col;
          std::size_t ls;
          lineCol(t.offset, line, col, ls);
          fail(peek(), "found " + quoted(peek()) + " where the '(' at line " + std::to_string(line) +
                           ", column " + std::to_string(col) + " should be closed",
               "')' or a binary operator");
        }
        take();
        return f;
      }
      default: {
        std::string found = quoted(t);
        fail(t, (t.kind == Tok::End ? "the formula ends early" : "unexpected " + found),
             "a formula (atom, true, false, '(' or a unary operator)");
      }
    }
  }

  static std::string joinInts(const std::vector<int>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s.empty() ? "none" : s;
  }
  static std::string joinStrs(const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s.empty() ? "none" : s;
  }

  Formula atom(const Token& t) {
    if (opt_.predicates) {
      const PredicateSet& ps = *opt_.predicates;
      std::vector<int> objs = ps.objects;
      std::sort(objs.begin(), objs.end());
      std::string exists = "objects " + joinInts(objs) + "; regions " + joinStrs(ps.regions);
      auto p = parseActionPredicate(t.text);
      if (!p)
        fail(t, "unknown predicate '" + t.text + "'",
             "grasp_<object> or release_<object>_<region> (" + exists + ")");
      if (std::find(objs.begin(), objs.end(), p->object) == objs.end())
        fail(t, "unknown object " + std::to_string(p->object) + " in '" + t.text + "'",
             "an object id among " + joinInts(objs));
      if (p->kind == ActionPredicate::Kind::Release &&
          std::find(ps.regions.begin(), ps.regions.end(), p->region) == ps.regions.end())
        fail(t, "unknown region '" + p->region + "' in '" + t.text + "'",
             "a region among " + joinStrs(ps.regions));
    }
    return ctx_.atom(t.text);
  }
};

}  // namespace

Formula parseLtl(LtlContext& ctx, std::string_view text, const ParseOptions& options) {
  Parser p(ctx, text, options);
  return p.run();
}

}  // namespace rimp::symbolic
