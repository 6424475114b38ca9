// `rimp ltl2ba` as a library function: output formats, task mode, exit codes and messages.
#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/ltl2ba_cli.hpp"
#include "rimp/symbolic/translator.hpp"

#include <gtest/gtest.h>

#include <sstream>

using namespace rimp::symbolic;

namespace {
int run(const std::vector<std::string>& args, std::string& out, std::string& err) {
  std::ostringstream o, e;
  int rc = runLtl2ba(args, o, e);
  out = o.str();
  err = e.str();
  return rc;
}
}  // namespace

TEST(Ltl2baCli, WritesEachFormat) {
  std::string out, err;
  EXPECT_EQ(run({"F(a && F b)"}, out, err), 0);
  EXPECT_EQ(out.rfind("HOA: v1", 0), 0u);
  EXPECT_EQ(run({"--spin", "F(a && F b)"}, out, err), 0);
  EXPECT_EQ(out.rfind("never {", 0), 0u);
  EXPECT_TRUE(intersectionIsEmpty(parseNeverClaim(out), translateLtl("!F(a && F b)")));
  EXPECT_EQ(run({"--dot", "F", "(a", "&&", "F", "b)"}, out, err), 0);  // unquoted words are joined
  EXPECT_EQ(out.rfind("digraph", 0), 0u);
}

TEST(Ltl2baCli, BadFormulaExitsTwoWithThePositionedMessage) {
  std::string out, err;
  EXPECT_EQ(run({"F(a &&"}, out, err), 2);
  EXPECT_NE(err.find("formula:1:7: error"), std::string::npos) << err;
  EXPECT_NE(err.find("^"), std::string::npos) << err;
  EXPECT_TRUE(out.empty());
}

TEST(Ltl2baCli, TaskModeAndPredicates) {
  std::string out, err;
  EXPECT_EQ(run({"--task", "F X grasp_1"}, out, err), 2);
  EXPECT_NE(err.find("next operator X"), std::string::npos) << err;
  EXPECT_EQ(run({"--task", "--objects", "1,2", "--regions", "r1", "F(grasp_3)"}, out, err), 2);
  EXPECT_NE(err.find("unknown object 3"), std::string::npos) << err;
  EXPECT_EQ(run({"--task", "--objects", "1", "--regions", "r1", "--stats", "F(grasp_1 && F release_1_r1)"}, out, err), 0);
  EXPECT_NE(err.find("states 3"), std::string::npos) << err;
}

TEST(Ltl2baCli, UsageErrors) {
  std::string out, err;
  EXPECT_EQ(run({}, out, err), 2);
  EXPECT_NE(err.find("missing FORMULA"), std::string::npos);
  EXPECT_EQ(run({"--hoa", "--dot", "a"}, out, err), 2);
  EXPECT_EQ(run({"--bogus", "a"}, out, err), 2);
  EXPECT_NE(err.find("unknown option '--bogus'"), std::string::npos);
  EXPECT_EQ(run({"--objects", "x", "a"}, out, err), 2);
  EXPECT_EQ(run({"--help"}, out, err), 0);
  EXPECT_NE(out.find("usage: rimp ltl2ba"), std::string::npos);
}

TEST(Ltl2baCli, ExplainShowsTheNominalActions) {
  std::string out, err;
  EXPECT_EQ(run({"--task", "--explain", "F(grasp_1 && F release_1_r1)"}, out, err), 0);
  EXPECT_NE(out.find("nominal actions: GraspObject(1) ReleaseObject(1, r1) (task accomplished)"), std::string::npos) << out;
  EXPECT_NE(out.find("distance of the initial state: 2"), std::string::npos) << out;
}
