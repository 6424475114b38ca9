// The paper's scenarios end to end: deploy/run.sh starts the four processes (and the
// recorder) on a domain of the test's own, loopback profile, lockstep; the run's folder is
// then checked: the outcome, zero collisions, the replanning condition each case is built
// for, a clean exit of every process, nothing left in /dev/shm.
#include "process_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

using namespace std::chrono_literals;

namespace {

struct Expectation {
  const char* scenario;
  int domain;
  int exit_code;                        // 0 accomplished, 1 infeasible
  std::vector<std::string> log_has;     // in rimp-reactive.log
  std::vector<std::string> log_lacks;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class PaperScenario : public ::testing::TestWithParam<Expectation> {};

// Wall-time budget of one run: sanitizer builds run the processes many times slower.
#ifdef RIMP_SLOW_BUILD
constexpr auto kRunBudget = std::chrono::seconds(880);
#else
constexpr auto kRunBudget = std::chrono::seconds(170);
#endif

}  // namespace

TEST_P(PaperScenario, RunsEndToEndAsExpected) {
  const auto& e = GetParam();
  const std::string out = ::testing::TempDir() + "/rimp-run-" + e.scenario;
  const auto shm_before = rimp::test::fastddsShm();
  auto env = rimp::test::envFor(e.domain);
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  rimp::test::Child run("/bin/bash",
                        {RIMP_SOURCE_DIR "/deploy/run.sh", RIMP_SOURCE_DIR "/deploy/scenarios/" + std::string(e.scenario) + ".yaml",
                         "--time-limit", "900", "--out", out},
                        env, out + ".stdout");
  const auto rc = run.waitExit(kRunBudget);
  ASSERT_TRUE(rc.has_value()) << e.scenario << " did not finish within " << kRunBudget.count() << " s; "
                              << slurp(out + ".stdout");
  EXPECT_EQ(*rc, e.exit_code) << slurp(out + ".stdout");

  const auto outcome = nlohmann::json::parse(slurp(out + "/outcome.json"));
  for (const auto& [process, code] : outcome.at("processes").items()) {
    EXPECT_EQ(code.get<int>(), 0) << process << " did not exit cleanly";
  }
  EXPECT_GE(outcome.at("processes").size(), 4u);
  const auto summary = nlohmann::json::parse(slurp(out + "/summary.json"));
  EXPECT_EQ(summary.at("collisions").at("count").get<int>(), 0) << summary.at("collisions").dump();
  const std::string log = slurp(out + "/rimp-reactive.log");
  for (const auto& s : e.log_has) EXPECT_NE(log.find(s), std::string::npos) << "rimp-reactive.log lacks '" << s << "'";
  for (const auto& s : e.log_lacks) EXPECT_EQ(log.find(s), std::string::npos) << "rimp-reactive.log has '" << s << "'";
  EXPECT_EQ(rimp::test::fastddsShm(), shm_before);
}

INSTANTIATE_TEST_SUITE_P(
    Paper, PaperScenario,
    ::testing::Values(
        Expectation{"single_object", 61, 0, {"succeeded"}, {}},
        Expectation{"replan_hidden", 62, 0, {"replan (i)"}, {"replan (ii)", "replan (iii)"}},
        Expectation{"replan_mean", 63, 0, {"replan (ii)"}, {"replan (i)", "replan (iii)"}},
        Expectation{"replan_waypoint", 64, 0, {"replan (iii)"}, {"replan (i)", "replan (ii)"}},
        Expectation{"failure_small_range", 65, 1, {"cannot localize"}, {}},
        Expectation{"failure_large_range", 66, 0, {"succeeded"}, {}},
        Expectation{"rotation", 67, 0, {"Fix mode"}, {}}),
    [](const ::testing::TestParamInfo<Expectation>& info) { return std::string(info.param.scenario); });
