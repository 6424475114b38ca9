// Cross-check against Spin's own translator (`spin -f`), as ltlcross does: small random formulas
// without X (Spin's LTL has none), a per-call time-out (Spin is exponential; skipped on time-out),
// its never claim read back and compared with ours on random lasso words and by product emptiness.
#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/translator.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <sys/stat.h>

using namespace rimp::symbolic;
using namespace rimp::symbolic::test_support;

namespace {
bool spinAvailable() {
  struct stat st {};
  return stat(RIMP_SPIN_PATH, &st) == 0;
}

// Runs spin -f with a time-out; returns false on time-out or failure.
bool spinNeverClaim(const std::string& spin_formula, std::string& out) {
  std::string cmd = "cd /tmp && timeout 2 " RIMP_SPIN_PATH " -f '" + spin_formula + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return false;
  std::array<char, 4096> buf{};
  out.clear();
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int rc = pclose(p);
  return rc == 0 && out.find("never") != std::string::npos;
}

bool hasNext(Formula f) {
  if (f->op == LtlOp::Next) return true;
  for (Formula k : f->kids)
    if (hasNext(k)) return true;
  return false;
}
}  // namespace

TEST(SpinCrossCheck, OurAutomataAgreeWithSpinOnRandomFormulas) {
  if (!spinAvailable()) GTEST_SKIP() << RIMP_SPIN_PATH << " not installed";
  std::mt19937_64 rng(424242);
  int compared = 0, skipped = 0;
  for (int i = 0; i < 1000 && compared < 210; ++i) {
    LtlContext c;
    auto atoms = atomNames(2 + i % 2);
    Formula f = randomFormula(c, rng, 3 + i % 9, atoms, i % 3 == 0);
    if (hasNext(f)) continue;
    std::string spin_text = toString(c, f, LtlSyntax::Spin);
    std::string claim;
    if (!spinNeverClaim(spin_text, claim)) {
      ++skipped;
      continue;
    }
    BuchiAutomaton theirs = parseNeverClaim(claim);
    BuchiAutomaton ours = translate(c, f);
    BuchiAutomaton ours_neg = translate(c, c.negation(f));
    EXPECT_TRUE(intersectionIsEmpty(theirs, ours_neg)) << spin_text << "\n" << claim;
    for (int k = 0; k < 15; ++k) {
      LassoWord w = randomLasso(rng, atoms);
      EXPECT_EQ(acceptsLasso(theirs, w), acceptsLasso(ours, w)) << spin_text << "\n" << claim;
    }
    ++compared;
  }
  EXPECT_GE(compared, 200) << "skipped (time-out or failure): " << skipped;
}

TEST(SpinCrossCheck, NeverClaimReaderUnderstandsSpinShortcuts) {
  // the atomic { g -> assert(!g) } form goes to accept_all; "accept_init:" over "T0_init:" marks it
  const char* claim =
      "never  {    /* <>(a && <>b) */\n"
      "T0_init:\n\tdo\n\t:: atomic { ((a) && (b)) -> assert(!((a) && (b))) }\n"
      "\t:: ((a)) -> goto T0_S4\n\t:: (1) -> goto T0_init\n\tod;\n"
      "T0_S4:\n\tdo\n\t:: atomic { ((b)) -> assert(!((b))) }\n\t:: (1) -> goto T0_S4\n\tod;\n"
      "accept_all:\n\tskip\n}\n";
  BuchiAutomaton ba = parseNeverClaim(claim);
  EXPECT_EQ(ba.stateCount(), 3);
  EXPECT_TRUE(intersectionIsEmpty(ba, translateLtl("!F(a && F b)")));
  EXPECT_FALSE(isEmpty(ba));
  EXPECT_THROW(parseNeverClaim("never {\nT0_init:\n\tif\n\t:: (a) -> goto nowhere\n\tfi;\n}\n"), std::invalid_argument);
  EXPECT_THROW(parseNeverClaim("never {\nT0_init:\n\tprintf(\"x\")\n}\n"), std::invalid_argument);
}
