// Size bounds on the formula families (symbolic.md, Section 2 "Minimal sizes", Section 4), with
// each automaton's language checked too.
#include "rimp/symbolic/families.hpp"
#include "rimp/symbolic/translator.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

using namespace rimp::symbolic;
using namespace rimp::symbolic::test_support;

namespace {
// Translates, checks the language against the negation and the semantics, returns the stats.
TranslationStats translateChecked(const std::string& text, int lassos = 30) {
  LtlContext c;
  Formula f = parseLtl(c, text);
  TranslationStats st;
  BuchiAutomaton a = translate(c, f, {}, &st);
  BuchiAutomaton n = translate(c, c.negation(f));
  EXPECT_TRUE(intersectionIsEmpty(a, n)) << text;
  std::vector<std::string> atoms;
  for (int i = 0; i < c.atomCount(); ++i) atoms.push_back(c.atomName(i));
  std::mt19937_64 rng(static_cast<std::uint64_t>(text.size()));
  for (int i = 0; i < lassos; ++i) {
    LassoWord w = randomLasso(rng, atoms, 3, 6);
    LassoEvaluator ev(c, w);
    EXPECT_EQ(acceptsLasso(a, w), ev.holds(f)) << text;
  }
  return st;
}
}  // namespace

TEST(Families, SequencingHasNPlusOneStates) {
  for (int n = 1; n <= 12; ++n) EXPECT_LE(translateChecked(families::sequencing(n)).ba_states, n + 1) << n;
  // every shortcut p_i & ... & p_j is an edge: 231 edges for n = 20 (pruning keeps 41)
  EXPECT_EQ(translateLtl(families::sequencing(20)).edgeCount(), 231u);
}

TEST(Families, GraspReleaseChainsAreSequencingsOfTwoM) {
  for (int m = 1; m <= 6; ++m) EXPECT_LE(translateChecked(families::graspReleaseChain(m)).ba_states, 2 * m + 1) << m;
}

TEST(Families, FConjunctionHasTwoToTheNStates) {
  for (int n = 1; n <= 7; ++n) EXPECT_LE(translateChecked(families::fConjunction(n), 10).ba_states, 1 << n) << n;
}

TEST(Families, GfConjunctionHasNPlusOneStatesFromOneGeneralizedState) {
  for (int n = 1; n <= 10; ++n) {
    auto st = translateChecked(families::gfConjunction(n), n <= 6 ? 30 : 5);
    EXPECT_LE(st.ba_states, n + 1) << n;
    // no subset construction over the pending F's: one generalized state with n marks
    EXPECT_EQ(st.gba_states, 1) << n;
    EXPECT_EQ(st.acceptance_sets, n) << n;
  }
}

TEST(Families, GfSequenceSplitsIntoRecurrences) {
  for (int n = 1; n <= 8; ++n) {
    auto st = translateChecked(families::gfSequence(n), 10);
    EXPECT_LE(st.ba_states, n + 1) << n;
    EXPECT_EQ(st.gba_states, 1) << n;
  }
}

TEST(Families, RearrangementHasThreeToTheKStates) {
  int bound = 1;
  for (int k = 1; k <= 5; ++k) {
    bound *= 3;
    EXPECT_LE(translateChecked(families::rearrangement(k), k <= 3 ? 30 : 4).ba_states, bound) << k;
  }
}

TEST(Families, FairResponseStaysLinear) {
  for (int n = 1; n <= 9; ++n) {
    auto st = translateChecked(families::fairResponse(n), n <= 5 ? 20 : 4);
    EXPECT_LE(st.ba_states, n + 2) << n;
    EXPECT_LE(st.gba_states, 2) << n;  // no exponential blow-up of the generalized automaton
  }
}

TEST(Families, UntilChains) {
  for (int n = 2; n <= 7; ++n) {
    EXPECT_LE(translateChecked(families::uRightChain(n)).ba_states, n) << n;
    EXPECT_LE(translateChecked(families::uLeftChain(n), 10).ba_states, 1 << (n - 1)) << n;
  }
}

TEST(Families, SomenziBloemAndEtessamiHolzmannPatternsTranslateCorrectly) {
  for (const auto& f : families::somenziBloemEtessamiHolzmann()) translateChecked(f, 20);
  EXPECT_EQ(translateChecked("G(p -> F q)").ba_states, 2);  // the response automaton of every tool
  EXPECT_EQ(translateChecked("!(G p -> F p)").ba_states, 1);
  EXPECT_TRUE(isEmpty(translateLtl("!(F F p <-> F p)")));
}

TEST(Families, DwyerPatternsTranslateCorrectly) {
  for (const auto& f : families::dwyerPatterns()) {
    auto st = translateChecked(f, 20);
    EXPECT_LE(st.ba_states, 8) << f;
  }
}
