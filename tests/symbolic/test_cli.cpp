// `rimp ltl2ba` as a library function: output formats, task mode, the state limit, exit codes and
// messages. (The command line itself, CLI11 in services/cli, is tested in tests/process.)
#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/ltl2ba_cli.hpp"
#include "rimp/symbolic/translator.hpp"

#include <gtest/gtest.h>

#include <sstream>

using namespace rimp::symbolic;

namespace {
int run(const Ltl2baRequest& request, std::string& out, std::string& err) {
  std::ostringstream o, e;
  int rc = runLtl2ba(request, o, e);
  out = o.str();
  err = e.str();
  return rc;
}
Ltl2baRequest of(const std::string& formula) {
  Ltl2baRequest r;
  r.formula = formula;
  return r;
}
}  // namespace

TEST(Ltl2baCli, WritesEachFormat) {
  std::string out, err;
  EXPECT_EQ(run(of("F(a && F b)"), out, err), 0);
  EXPECT_EQ(out.rfind("HOA: v1", 0), 0u);
  auto spin = of("F(a && F b)");
  spin.format = Ltl2baRequest::Format::Spin;
  EXPECT_EQ(run(spin, out, err), 0);
  EXPECT_EQ(out.rfind("never {", 0), 0u);
  EXPECT_TRUE(intersectionIsEmpty(parseNeverClaim(out), translateLtl("!F(a && F b)")));
  auto dot = of("F (a && F b)");
  dot.format = Ltl2baRequest::Format::Dot;
  EXPECT_EQ(run(dot, out, err), 0);
  EXPECT_EQ(out.rfind("digraph", 0), 0u);
}

TEST(Ltl2baCli, BadFormulaExitsTwoWithThePositionedMessage) {
  std::string out, err;
  EXPECT_EQ(run(of("F(a &&"), out, err), 2);
  EXPECT_NE(err.find("formula:1:7: error"), std::string::npos) << err;
  EXPECT_NE(err.find("^"), std::string::npos) << err;
  EXPECT_TRUE(out.empty());
}

TEST(Ltl2baCli, TaskModeAndPredicates) {
  std::string out, err;
  auto next = of("F X grasp_1");
  next.task = true;
  EXPECT_EQ(run(next, out, err), 2);
  EXPECT_NE(err.find("next operator X"), std::string::npos) << err;
  auto unknown = of("F(grasp_3)");
  unknown.task = true;
  unknown.have_objects = true;
  unknown.objects = {1, 2};
  unknown.regions = {"r1"};
  EXPECT_EQ(run(unknown, out, err), 2);
  EXPECT_NE(err.find("unknown object 3"), std::string::npos) << err;
  auto ok = of("F(grasp_1 && F release_1_r1)");
  ok.task = true;
  ok.have_objects = true;
  ok.objects = {1};
  ok.regions = {"r1"};
  ok.stats = true;
  EXPECT_EQ(run(ok, out, err), 0);
  EXPECT_NE(err.find("states 3"), std::string::npos) << err;
}

TEST(Ltl2baCli, ExplainShowsTheNominalActions) {
  std::string out, err;
  auto r = of("F(grasp_1 && F release_1_r1)");
  r.task = true;
  r.explain = true;
  EXPECT_EQ(run(r, out, err), 0);
  EXPECT_NE(out.find("nominal actions: GraspObject(1) ReleaseObject(1, r1) (task accomplished)"), std::string::npos) << out;
  EXPECT_NE(out.find("distance of the initial state: 2"), std::string::npos) << out;
}

// F a0 && ... && F a15 has 2^16 generalized states: the default limit refuses it with a message
// (exit 1) instead of running out of memory; a raised limit lets a smaller one through.
TEST(Ltl2baCli, TheStateLimitIsReportedNotExhausted) {
  std::string formula;
  for (int i = 0; i < 16; ++i) formula += (i ? " && F a" : "F a") + std::to_string(i);
  std::string out, err;
  EXPECT_EQ(run(of(formula), out, err), 1);
  EXPECT_NE(err.find("more than 10000 generalized automaton states"), std::string::npos) << err;
  EXPECT_NE(err.find("--max-states"), std::string::npos) << err;
  EXPECT_TRUE(out.empty());
  auto small = of("F a0 && F a1 && F a2 && F a3");  // 16 generalized states
  small.max_states = 8;
  EXPECT_EQ(run(small, out, err), 1);
  EXPECT_NE(err.find("more than 8 "), std::string::npos) << err;
  small.max_states = 100;
  EXPECT_EQ(run(small, out, err), 0) << err;
  EXPECT_THROW(translateLtl(formula), StateLimitError);
}
