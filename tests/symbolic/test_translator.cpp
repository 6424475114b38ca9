// Translator: language checks as ltlcross does them (A_phi ∩ A_not_phi empty, lasso words accepted
// by exactly one, and agreement with the direct semantics), every rewrite rule checked by product
// emptiness, and the writers.
#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/rewrite.hpp"
#include "rimp/symbolic/translator.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

using namespace rimp::symbolic;
using namespace rimp::symbolic::test_support;

namespace {

struct LanguageCheck {
  int formulas{0};
  int lassos{0};
};

// Checks phi against its negation and against the semantics; returns a failure text or "".
std::string checkFormula(LtlContext& c, Formula f, std::mt19937_64& rng, const std::vector<std::string>& atoms,
                         int lassos, const TranslateOptions& opt = {}) {
  std::string text = toString(c, f);
  BuchiAutomaton a = translate(c, f, opt);
  BuchiAutomaton n = translate(c, c.negation(f), opt);
  if (!intersectionIsEmpty(a, n)) return "L(A_phi) ∩ L(A_not_phi) not empty: " + text;
  for (int i = 0; i < lassos; ++i) {
    LassoWord w = randomLasso(rng, atoms);
    bool in_a = acceptsLasso(a, w), in_n = acceptsLasso(n, w);
    if (in_a == in_n) return "lasso accepted by " + std::string(in_a ? "both" : "neither") + ": " + text;
    LassoEvaluator ev(c, w);
    if (ev.holds(f) != in_a) return "automaton disagrees with the semantics on a lasso: " + text;
  }
  return "";
}

}  // namespace

TEST(Translator, RandomFullLtlFormulasAndTheirNegationsHaveComplementaryLanguages) {
  std::mt19937_64 rng(20240601);
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    LtlContext c;
    auto atoms = atomNames(2 + i % 3);
    Formula f = randomFormula(c, rng, 4 + i % 22, atoms, false);
    std::string fail = checkFormula(c, f, rng, atoms, 12);
    EXPECT_EQ(fail, "");
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST(Translator, RandomTaskFragmentFormulasAndTheirNegationsHaveComplementaryLanguages) {
  std::mt19937_64 rng(99);
  for (int i = 0; i < 250; ++i) {
    LtlContext c;
    auto atoms = atomNames(2 + i % 3);
    Formula f = randomFormula(c, rng, 4 + i % 22, atoms, true);
    EXPECT_EQ(checkFormula(c, f, rng, atoms, 12), "");
  }
}

TEST(Translator, UnsimplifiedTranslationAgreesWithTheSemanticsToo) {
  std::mt19937_64 rng(5);
  TranslateOptions raw;
  raw.rewrite = false;
  raw.simplify = false;
  for (int i = 0; i < 80; ++i) {
    LtlContext c;
    auto atoms = atomNames(3);
    Formula f = randomFormula(c, rng, 4 + i % 14, atoms, i % 2 == 1);
    EXPECT_EQ(checkFormula(c, f, rng, atoms, 8, raw), "");
  }
}

TEST(Translator, RegressionFormulas) {
  // formulas that once failed or that exercise corner cases of the construction
  const char* cases[] = {
      "true", "false", "a & !a", "X false", "G F a | F G b", "F G a & G F b", "(a U b) R c",
      "G(a -> F b)", "!(G F a -> G(q -> F r))", "X X a U b", "G(a U X b)", "(G F a) U b",
      "F(a & X G !a)", "G F (a & F b & X c)", "(a W b) M c", "X (a R (b U c))", "G(F a | F b)",
      "F a <-> G b", "(a U b) & (c U b) & (a R d)", "G F X a & F G !a",
      // the pseudo initial state once took the index of a state created while computing it
      "a | X b", "c & X b", "(c & a) | (!c <-> X b)", "b -> (b M G X a)", "G (G b & G F b) & X c",
  };
  std::mt19937_64 rng(3);
  for (const char* s : cases) {
    LtlContext c;
    Formula f = parseLtl(c, s);
    EXPECT_EQ(checkFormula(c, f, rng, {"a", "b", "c", "d", "q", "r"}, 30), "") << s;
  }
}

TEST(Translator, TrueAcceptsEverythingAndFalseNothing) {
  auto t = translateLtl("true");
  auto f = translateLtl("false");
  EXPECT_EQ(t.stateCount(), 1);
  EXPECT_TRUE(t.accepting[0]);
  EXPECT_TRUE(isEmpty(f));
  EXPECT_FALSE(isEmpty(t));
  EXPECT_TRUE(isEmpty(translateLtl("G a & F !a")));
}

struct RuleExample {
  const char* input;
  const char* rule;
};

TEST(RewriteRules, EveryRuleIsAnEquivalenceByProductEmptiness) {
  const RuleExample examples[] = {
      {"X true & a", "X-constant"},
      {"a & false", "boolean-absorb"},
      {"a & true", "boolean-unit"},
      {"G a & F !a & b", "and-contradiction"},
      {"a | !a", "or-tautology"},
      {"G a & a", "and-implication"},
      {"a | (a & b)", "or-implication"},
      {"X a & X b", "X-and"},
      {"(a U c) & (b U c)", "U-and-shared-right"},
      {"(c R a) & (c R b)", "R-and-shared-left"},
      {"G a & G b", "R-and-shared-left"},
      {"F G a & F G b", "FG-and"},
      {"X a | X b", "X-or"},
      {"(c U a) | (c U b)", "U-or-shared-left"},
      {"G F a | G F b", "GF-or"},
      {"(a R c) | (b R c)", "R-or-shared-right"},
      {"(a U true) & b", "U-constant-right"},
      {"false U a", "U-false-left"},
      {"(a & b) U a", "U-implied"},
      {"a U (a U b)", "U-idempotent"},
      {"F F a", "U-idempotent"},
      {"F (a U b)", "F-of-U"},
      {"F G F a", "FGF"},
      {"(a R true) & b", "R-constant-right"},
      {"true R a", "R-true-left"},
      {"(a | b) R a", "R-implied"},
      {"a R (a R b)", "R-idempotent"},
      {"G (a R b)", "G-of-R"},
      {"G F G a", "GFG"},
      {"G F X a", "GFX"},
      {"G F (a & F b)", "GF-and-split"},
      {"G F (a & G F b & F G c)", "GF-and-split"},
      {"G (a & F b)", "G-and-split"},
  };
  TranslateOptions raw;  // the check must not rely on the rules it checks
  raw.rewrite = false;
  std::set<std::string> covered;
  for (const auto& ex : examples) {
    LtlContext c;
    Formula in = toNnf(c, parseLtl(c, ex.input));
    RewriteStats st;
    Formula out = simplifyNnf(c, in, &st);
    EXPECT_GT(st.fired[ex.rule], 0) << ex.input << " did not fire " << ex.rule;
    EXPECT_NE(in, out) << ex.input;
    for (const auto& [name, n] : st.fired) covered.insert(name);
    // in <-> out: both in & !out and !in & out are empty
    auto left = translate(c, c.conj({in, negateNnf(c, out)}), raw);
    auto right = translate(c, c.conj({negateNnf(c, in), out}), raw);
    EXPECT_TRUE(isEmpty(left)) << ex.input << " -> " << toString(c, out);
    EXPECT_TRUE(isEmpty(right)) << ex.input << " -> " << toString(c, out);
  }
  for (const auto& name : rewriteRuleNames()) EXPECT_TRUE(covered.count(name)) << "rule without example: " << name;
}

TEST(RewriteRules, RandomFormulasKeepTheirLanguageUnderRewriting) {
  std::mt19937_64 rng(11);
  TranslateOptions raw;
  raw.rewrite = false;
  for (int i = 0; i < 150; ++i) {
    LtlContext c;
    Formula f = toNnf(c, randomFormula(c, rng, 4 + i % 18, atomNames(3), i % 3 == 0));
    Formula g = simplifyNnf(c, f);
    EXPECT_TRUE(isEmpty(translate(c, c.conj({f, negateNnf(c, g)}), raw))) << toString(c, f) << " -> " << toString(c, g);
    EXPECT_TRUE(isEmpty(translate(c, c.conj({negateNnf(c, f), g}), raw))) << toString(c, f) << " -> " << toString(c, g);
  }
}

TEST(RewriteRules, SyntacticImplicationIsSoundOnRandomPairs) {
  std::mt19937_64 rng(17);
  int implied = 0;
  TranslateOptions raw;
  raw.rewrite = false;
  for (int i = 0; i < 400; ++i) {
    LtlContext c;
    auto atoms = atomNames(2);
    Formula a = toNnf(c, randomFormula(c, rng, 2 + i % 6, atoms, false));
    Formula b = toNnf(c, randomFormula(c, rng, 2 + i % 6, atoms, false));
    if (!syntacticImplies(c, a, b)) continue;
    ++implied;
    EXPECT_TRUE(isEmpty(translate(c, c.conj({a, negateNnf(c, b)}), raw))) << toString(c, a) << " => " << toString(c, b);
  }
  EXPECT_GT(implied, 10);
}

TEST(Writers, HoaHasTheHeaderAndOneBodyEntryPerState) {
  auto ba = translateLtl("F(grasp_1 && F release_1_r1)");
  std::ostringstream out;
  writeHoa(ba, out);
  std::string s = out.str();
  EXPECT_EQ(s.rfind("HOA: v1\n", 0), 0u);
  EXPECT_NE(s.find("States: " + std::to_string(ba.stateCount()) + "\n"), std::string::npos);
  EXPECT_NE(s.find("AP: 2 \"grasp_1\" \"release_1_r1\""), std::string::npos) << s;
  EXPECT_NE(s.find("Acceptance: 1 Inf(0)"), std::string::npos);
  EXPECT_NE(s.find("--BODY--"), std::string::npos);
  EXPECT_NE(s.find("--END--"), std::string::npos);
  std::size_t states = 0;
  for (std::size_t p = s.find("State: "); p != std::string::npos; p = s.find("State: ", p + 1)) ++states;
  EXPECT_EQ(states, static_cast<std::size_t>(ba.stateCount()));
}

TEST(Writers, NeverClaimReadsBackToTheSameLanguage) {
  std::mt19937_64 rng(23);
  for (int i = 0; i < 60; ++i) {
    LtlContext c;
    Formula f = randomFormula(c, rng, 4 + i % 15, atomNames(3), false);
    auto ba = translate(c, f);
    std::ostringstream out;
    writeNeverClaim(ba, out);
    auto back = parseNeverClaim(out.str());
    auto neg = translate(c, c.negation(f));
    EXPECT_TRUE(intersectionIsEmpty(back, neg)) << out.str();
    for (int k = 0; k < 10; ++k) {
      auto w = randomLasso(rng, atomNames(3));
      EXPECT_EQ(acceptsLasso(back, w), acceptsLasso(ba, w)) << out.str();
    }
  }
}

TEST(Writers, DotShowsTheMetricOnStates) {
  auto ba = translateLtl("F(a && F b)");
  std::vector<int> d(static_cast<std::size_t>(ba.stateCount()), 3);
  d[0] = -1;
  std::ostringstream out;
  writeDot(ba, out, &d);
  EXPECT_NE(out.str().find("d=3"), std::string::npos);
  EXPECT_NE(out.str().find("d=inf"), std::string::npos);
  EXPECT_NE(out.str().find("doublecircle"), std::string::npos);
}

TEST(Writers, OutputIsDeterministic) {
  auto a = translateLtl("F(a & F b) & F(c & F d) & G F e");
  auto b = translateLtl("F(c & F d) & G F e & F(a & F b)");
  std::ostringstream x, y;
  writeHoa(a, x);
  writeHoa(b, y);
  std::string sx = x.str(), sy = y.str();
  sx = sx.substr(sx.find("States:"));
  sy = sy.substr(sy.find("States:"));
  EXPECT_EQ(sx, sy);
}

TEST(Translator, LimitsAreReportedNotCrashed) {
  TranslateOptions small;
  small.max_states = 8;
  EXPECT_THROW(translateLtl("F a & F b & F c & F d & F e", {}, small), std::runtime_error);
  std::string many = "F x0";
  for (int i = 1; i < 70; ++i) many += " & F x" + std::to_string(i);
  EXPECT_THROW(translateLtl(many), std::invalid_argument);
}
