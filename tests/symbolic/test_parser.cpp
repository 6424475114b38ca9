// Parser: Spin and Spot syntax, precedence, hash-consing, positioned errors, task mode, predicates.
#include "rimp/symbolic/ltl.hpp"
#include "rimp/symbolic/rewrite.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace rimp::symbolic;

namespace {
Formula P(LtlContext& c, const std::string& s, const ParseOptions& o = {}) { return parseLtl(c, s, o); }

LtlParseError errorOf(const std::string& s, const ParseOptions& o = {}) {
  LtlContext c;
  try {
    parseLtl(c, s, o);
  } catch (const LtlParseError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for '" << s << "'";
  return LtlParseError("", 0, 0, "", "");
}
}  // namespace

TEST(LtlParser, SpinAndSpotSpellingsGiveTheSameNode) {
  LtlContext c;
  EXPECT_EQ(P(c, "[]<>a && <>b"), P(c, "G F a & F b"));
  EXPECT_EQ(P(c, "a /\\ b"), P(c, "a && b"));
  EXPECT_EQ(P(c, "a \\/ b"), P(c, "a | b"));
  EXPECT_EQ(P(c, "~a"), P(c, "!a"));
  EXPECT_EQ(P(c, "a => b"), P(c, "a -> b"));
  EXPECT_EQ(P(c, "a <=> b"), P(c, "a <-> b"));
  EXPECT_EQ(P(c, "1"), P(c, "true"));
  EXPECT_EQ(P(c, "0"), P(c, "false"));
  EXPECT_EQ(P(c, "a V b"), P(c, "a R b"));
  EXPECT_EQ(P(c, "\"a\""), P(c, "a"));
}

TEST(LtlParser, UppercaseOperatorLettersAreAlwaysOperators) {
  LtlContext c;
  EXPECT_EQ(P(c, "GFgrasp_1"), P(c, "G F grasp_1"));
  EXPECT_EQ(P(c, "aUb"), P(c, "a U b"));
  EXPECT_EQ(P(c, "Xa"), P(c, "X a"));
}

TEST(LtlParser, PrecedenceFollowsTheDesignNote) {
  LtlContext c;
  EXPECT_EQ(P(c, "a || b && c"), P(c, "a || (b && c)"));
  EXPECT_EQ(P(c, "a -> b -> c"), P(c, "a -> (b -> c)"));
  EXPECT_EQ(P(c, "!a U b"), P(c, "(!a) U b"));
  EXPECT_EQ(P(c, "a U b && c"), P(c, "(a U b) && c"));
  EXPECT_EQ(P(c, "a && b U c"), P(c, "a && (b U c)"));
  EXPECT_EQ(P(c, "a -> b || c"), P(c, "a -> (b || c)"));
  EXPECT_EQ(P(c, "a <-> b -> c"), P(c, "a <-> (b -> c)"));
  EXPECT_EQ(P(c, "F a U b"), P(c, "(F a) U b"));
  EXPECT_NE(P(c, "a -> b -> c"), P(c, "(a -> b) -> c"));
}

TEST(LtlParser, HashConsingMakesCommutedAndRegroupedOperandsOneNode) {
  LtlContext c;
  EXPECT_EQ(P(c, "a && b"), P(c, "b && a"));
  EXPECT_EQ(P(c, "(a && b) && c"), P(c, "a && (b && c)"));
  EXPECT_EQ(P(c, "a || a"), P(c, "a"));
  EXPECT_NE(P(c, "a U b"), P(c, "b U a"));
  std::size_t n = c.nodeCount();
  P(c, "F(a && F b) && F(a && F b)");
  P(c, "F(a && F b)");
  EXPECT_LE(c.nodeCount(), n + 6);  // F b, a&&Fb, F(..) and nothing twice
}

TEST(LtlParser, PrintedFormulasReadBackToTheSameFormula) {
  std::mt19937_64 rng(7);
  auto atoms = test_support::atomNames(3);
  for (int i = 0; i < 300; ++i) {
    LtlContext c;
    Formula f = test_support::randomFormula(c, rng, 3 + i % 20, atoms, i % 2 == 0);
    std::string s = toString(c, f, LtlSyntax::Spot);
    Formula g = P(c, s);
    EXPECT_EQ(toNnf(c, f), toNnf(c, g)) << s;
  }
}

TEST(LtlParser, ChainedBinaryTemporalOperatorsAreRejectedAsAmbiguous) {
  auto e = errorOf("a U b U c");
  EXPECT_EQ(e.column(), 7);
  EXPECT_NE(std::string(e.what()).find("ambiguous"), std::string::npos);
  EXPECT_NE(std::string(e.what()).find("add parentheses"), std::string::npos);
  LtlContext c;
  EXPECT_NO_THROW(P(c, "(a U b) U c"));
  EXPECT_NO_THROW(P(c, "a U (b U c)"));
  auto q = errorOf("a <-> b <-> c");
  EXPECT_EQ(q.column(), 9);
  EXPECT_NE(q.reason().find("not chainable"), std::string::npos);
}

struct Malformed {
  const char* text;
  int line;
  int column;
};

TEST(LtlParser, EveryMalformedFormulaOfTheCorpusGivesItsPosition) {
  const Malformed corpus[] = {
      {"", 1, 1},           {"   ", 1, 4},            {"a &&", 1, 5},          {"&& a", 1, 1},
      {"a b", 1, 3},        {"(a", 1, 3},             {"a)", 1, 2},            {"()", 1, 2},
      {"a U b U c", 1, 7},  {"a U b R c", 1, 7},      {"a <-> b <-> c", 1, 9}, {"F", 1, 2},
      {"G(a", 1, 4},        {"a -", 1, 3},            {"a < b", 1, 3},         {"a = b", 1, 3},
      {"A", 1, 1},          {"grasp_A", 1, 7},        {"a & & b", 1, 5},       {"!", 1, 2},
      {"X)", 1, 2},         {"a U", 1, 4},            {"U a", 1, 1},           {"\"abc", 1, 1},
      {"\"\"", 1, 1},       {"2a", 1, 1},             {"a || || b", 1, 6},     {"a -> ", 1, 6},
      {"(a && b", 1, 8},    {"((a)", 1, 5},           {"a))", 1, 2},           {"F(a && )", 1, 8},
      {"a\n&& b c", 2, 6},  {"a\n\n  )", 3, 3},       {"[a]", 1, 1},           {"<a>", 1, 1},
      {"a $ b", 1, 3},      {"a W b M c", 1, 7},      {"true false", 1, 6},    {"a ->", 1, 5},
      {"1a", 1, 1},         {"a /", 1, 3},            {"a \\ b", 1, 3},        {"G F", 1, 4},
      {"a U (b", 1, 7},     {"a && (b || )", 1, 12},  {"X X", 1, 4},           {"a <=", 1, 3},
      {"-> a", 1, 1},       {"a U b U c U d", 1, 7},  {"(a U b) U c U d", 1, 13}, {"\xc3\xa9", 1, 1},
      {"F (a) b", 1, 7},    {"a & (b | c", 1, 11},    {"G(a -> F b", 1, 11},   {"a\tb", 1, 3},
  };
  ASSERT_GE(sizeof(corpus) / sizeof(corpus[0]), 50u);
  for (const auto& m : corpus) {
    auto e = errorOf(m.text);
    EXPECT_EQ(e.line(), m.line) << "'" << m.text << "': " << e.what();
    EXPECT_EQ(e.column(), m.column) << "'" << m.text << "': " << e.what();
    std::string what = e.what();
    EXPECT_NE(what.find("formula:" + std::to_string(m.line) + ":" + std::to_string(m.column) + ":"),
              std::string::npos)
        << what;
    EXPECT_FALSE(e.expected().empty()) << what;
    // the caret sits under the offending column
    std::string last = what.substr(what.rfind('\n') + 1);
    EXPECT_EQ(last.find('^'), static_cast<std::size_t>(m.column + 1)) << what;
  }
}

TEST(LtlParser, UnclosedParenthesisNamesWhereItWasOpened) {
  auto e = errorOf("F(a && (b || c)");
  EXPECT_NE(std::string(e.what()).find("line 1, column 2"), std::string::npos) << e.what();
  EXPECT_NE(e.expected().find("')'"), std::string::npos);
}

TEST(LtlParser, ErrorsShowTheSourceName) {
  ParseOptions o;
  o.source = "scenario.yaml:task";
  auto e = errorOf("F(", o);
  EXPECT_EQ(std::string(e.what()).rfind("scenario.yaml:task:1:3:", 0), 0u) << e.what();
}

TEST(LtlParser, TaskModeRejectsNextAndSaysWhy) {
  ParseOptions o;
  o.mode = LtlMode::Task;
  auto e = errorOf("F(grasp_1 && X release_1_r1)", o);
  EXPECT_EQ(e.column(), 14);
  EXPECT_NE(e.reason().find("next operator X"), std::string::npos) << e.what();
  EXPECT_NE(e.reason().find("paper"), std::string::npos);
}

TEST(LtlParser, TaskModeRejectsNegationCitingFootnoteOne) {
  ParseOptions o;
  o.mode = LtlMode::Task;
  for (const char* s : {"F !grasp_1", "F(grasp_1) -> F(grasp_2)", "grasp_1 <-> grasp_2", "~grasp_1"}) {
    auto e = errorOf(s, o);
    EXPECT_NE(e.reason().find("footnote 1"), std::string::npos) << e.what();
    EXPECT_NE(e.reason().find("reactive controller"), std::string::npos) << e.what();
  }
  LtlContext c;
  EXPECT_NO_THROW(P(c, "F(grasp_1 && F release_1_r1) && G F grasp_2 && (grasp_1 U grasp_2)", o));
  EXPECT_NO_THROW(P(c, "X !a", {}));  // full mode takes both
}

TEST(LtlParser, UnknownPredicatesNameWhatExists) {
  ParseOptions o;
  o.mode = LtlMode::Task;
  o.predicates = PredicateSet{{1, 2}, {"r1", "r2"}};
  auto e = errorOf("F(grasp_3 && F release_3_r1)", o);
  EXPECT_EQ(e.column(), 3);
  EXPECT_NE(e.reason().find("unknown object 3"), std::string::npos) << e.what();
  EXPECT_NE(e.expected().find("1, 2"), std::string::npos) << e.what();
  auto r = errorOf("F(grasp_1 && F release_1_r9)", o);
  EXPECT_EQ(r.column(), 16);
  EXPECT_NE(r.reason().find("unknown region 'r9'"), std::string::npos) << r.what();
  EXPECT_NE(r.expected().find("r1, r2"), std::string::npos) << r.what();
  auto u = errorOf("F pick_1", o);
  EXPECT_NE(u.reason().find("unknown predicate 'pick_1'"), std::string::npos) << u.what();
  EXPECT_NE(u.expected().find("grasp_<object>"), std::string::npos) << u.what();
  EXPECT_NE(u.expected().find("objects 1, 2; regions r1, r2"), std::string::npos) << u.what();
  auto z = errorOf("F grasp_01", o);
  EXPECT_NE(z.reason().find("unknown predicate"), std::string::npos) << z.what();
  LtlContext c;
  EXPECT_NO_THROW(P(c, "F(grasp_2 && F release_2_r2)", o));
}

TEST(LtlParser, ActionPredicatesReadBothKinds) {
  auto g = parseActionPredicate("grasp_12");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->kind, ActionPredicate::Kind::Grasp);
  EXPECT_EQ(g->object, 12);
  EXPECT_EQ(g->toString(), "GraspObject(12)");
  auto r = parseActionPredicate("release_3_table_top");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->region, "table_top");
  EXPECT_EQ(r->toString(), "ReleaseObject(3, table_top)");
  EXPECT_EQ(r->name(), "release_3_table_top");
  EXPECT_FALSE(parseActionPredicate("release_3"));
  EXPECT_FALSE(parseActionPredicate("release_3_"));
  EXPECT_FALSE(parseActionPredicate("grasp_"));
  EXPECT_FALSE(parseActionPredicate("grasp_1x"));
}

TEST(LtlParser, TaskFragmentCheckMatchesTheModes) {
  LtlContext c;
  EXPECT_TRUE(isTaskFragment(P(c, "F(a && F b) && G F c && (a W b)")));
  EXPECT_FALSE(isTaskFragment(P(c, "F(a && X b)")));
  EXPECT_FALSE(isTaskFragment(P(c, "F !a")));
  EXPECT_FALSE(isTaskFragment(P(c, "a -> F b")));
}

TEST(LtlPrinter, SpinSyntaxHasNoWeakOperatorsAndParenthesisesEverything) {
  LtlContext c;
  std::string s = toString(c, P(c, "(a W b) && (c M d) && G F e && (a U (b U c))"), LtlSyntax::Spin);
  EXPECT_EQ(s.find('W'), std::string::npos) << s;
  EXPECT_EQ(s.find('M'), std::string::npos) << s;
  EXPECT_EQ(s.find("F "), std::string::npos) << s;
  EXPECT_NE(s.find("[] <>"), std::string::npos) << s;
  EXPECT_NE(s.find("a U (b U c)"), std::string::npos) << s;
  // Spot output of a chain keeps its grouping explicit
  EXPECT_EQ(toString(c, P(c, "(a U b) U c")), "(a U b) U c");
}

TEST(LtlParser, DeepNestingIsAnErrorNotACrash) {
  std::string deep(5000, '(');
  deep += "a" + std::string(5000, ')');
  auto e = errorOf(deep);
  EXPECT_NE(e.reason().find("nested more than"), std::string::npos) << e.reason();
  auto n = errorOf(std::string(5000, '!') + "a");
  EXPECT_NE(n.reason().find("nested more than"), std::string::npos);
  auto i = errorOf([] {
    std::string s = "a";
    for (int k = 0; k < 3000; ++k) s += " -> a";
    return s;
  }());
  EXPECT_NE(i.reason().find("nested more than"), std::string::npos);
  LtlContext c;
  std::string ok(300, '(');
  ok += "a" + std::string(300, ')');
  EXPECT_NO_THROW(parseLtl(c, ok));
}
