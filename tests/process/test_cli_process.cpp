// The `rimp` command against a running rimp-sim: topics, echo, pub.
#include "process_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

using namespace std::chrono_literals;

namespace {

using rimp::test::envFor;
using rimp::test::settingsFor;

const std::string kSim = RIMP_SIM_EXE;
const std::string kCli = RIMP_CLI_EXE;
const std::string kScene = RIMP_SOURCE_DIR "/tests/process/data/sim_drive.yaml";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs `rimp ARGS` to completion; returns (exit code, stdout).
std::pair<int, std::string> runCli(const std::vector<std::string>& args, int domain, const std::string& tag) {
  const std::string out = ::testing::TempDir() + "/rimp_cli_" + tag + ".out";
  rimp::test::Child cli(kCli, args, envFor(domain), out);
  const auto rc = cli.waitExit(30s);
  return {rc.value_or(-1), slurp(out)};
}

class CliAgainstSim : public ::testing::Test {
 protected:
  // ctest runs every test as its own process, in parallel: one domain per test, or two
  // simulators would share a domain.
  static int domainOf(const std::string& test) {
    if (test.find("Echo") != std::string::npos) return 41;
    if (test.find("Topics") != std::string::npos) return 44;
    return 45;
  }
  void SetUp() override {
    kDomain = domainOf(::testing::UnitTest::GetInstance()->current_test_info()->name());
    sim_ = std::make_unique<rimp::test::Child>(kSim, std::vector<std::string>{kScene}, envFor(kDomain));
    ASSERT_TRUE(sim_->started());
  }
  void TearDown() override {
    sim_->signal(SIGTERM);
    EXPECT_EQ(sim_->waitExit(2s).value_or(-1), 0);
  }
  std::unique_ptr<rimp::test::Child> sim_;
  int kDomain{0};
};

}  // namespace

TEST_F(CliAgainstSim, EchoPrintsRobotStateAsJsonLines) {
  const auto [rc, out] = runCli({"echo", "robot/state", "--count", "3", "--timeout", "20"}, kDomain, "echo");
  ASSERT_EQ(rc, 0) << out;
  std::istringstream lines(out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_DOUBLE_EQ(j.at("pose").at("x").get<double>(), 1.0);  // nobody drives: it stays at the start
    EXPECT_EQ(j.at("gripper").get<std::string>(), "GRIPPER_OPEN");
    ++n;
  }
  EXPECT_EQ(n, 3);
}

TEST_F(CliAgainstSim, TopicsListsTheSimulatorsTopicsWithRosTypeNames) {
  const auto [rc, out] = runCli({"topics", "--timeout", "3"}, kDomain, "topics");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("rt/rimp/robot/state"), std::string::npos) << out;
  EXPECT_NE(out.find("rimp::msg::dds_::RobotState_"), std::string::npos) << out;
  EXPECT_NE(out.find("rt/rimp/robot/cmd_vel"), std::string::npos) << out;
  EXPECT_NE(out.find("reliable/transient-local"), std::string::npos) << out;
}

TEST_F(CliAgainstSim, PubDrivesTheRobotAndGripperRefusalsCarryAReason) {
  const auto [rc, out] = runCli({"pub", "cmd_vel", "0.4", "0.0", "--duration", "1.0"}, kDomain, "pub");
  ASSERT_EQ(rc, 0) << out;
  const auto [rc2, state] = runCli({"echo", "robot/state", "--count", "1", "--timeout", "20"}, kDomain, "echo2");
  ASSERT_EQ(rc2, 0);
  const auto j = nlohmann::json::parse(state.substr(0, state.find('\n')));
  EXPECT_NEAR(j.at("pose").at("x").get<double>(), 1.4, 0.05);  // 0.4 m/s for about 1 s
  // Object 1 is metres away: the grasp is refused, with a reason, and rimp exits 1.
  const auto [rc3, answer] = runCli({"pub", "gripper", "grasp", "1"}, kDomain, "grip");
  EXPECT_EQ(rc3, 1);
  const auto r = nlohmann::json::parse(answer.substr(0, answer.find('\n')));
  EXPECT_FALSE(r.at("accepted").get<bool>());
  EXPECT_FALSE(r.at("reason").get<std::string>().empty());
}

TEST(CliUsage, BadArgumentsExitWithTwo) {
  EXPECT_EQ(runCli({"frobnicate"}, 42, "bad1").first, 2);
  EXPECT_EQ(runCli({"echo", "no/such/topic"}, 42, "bad2").first, 2);
  EXPECT_EQ(runCli({"pub", "cmd_vel", "fast", "0"}, 42, "bad3").first, 2);
  EXPECT_EQ(runCli({"pub", "gripper", "grasp", "0"}, 42, "bad4").first, 2);
  EXPECT_EQ(runCli({"echo", "robot/state", "--count", "-3"}, 42, "bad5").first, 2);
}

TEST(CliSymbolic, TaskExplainGivesTheNominalSequenceOfFigureOne) {
  const auto [rc, out] = runCli({"task", "explain", RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml"}, 43, "explain");
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("nominal actions: GraspObject(1) ReleaseObject(1, r1) (task accomplished)"), std::string::npos) << out;
  EXPECT_NE(out.find("distance of the initial state: 2"), std::string::npos) << out;
}

TEST(CliSymbolic, Ltl2baRejectsNextInTaskModeWithExitTwo) {
  EXPECT_EQ(runCli({"ltl2ba", "--task", "F(grasp_1 && X grasp_2)"}, 43, "ltl_bad").first, 2);
  const auto [rc, out] = runCli({"ltl2ba", "--hoa", "GF a && GF b"}, 43, "ltl_ok");
  ASSERT_EQ(rc, 0);
  EXPECT_NE(out.find("HOA: v1"), std::string::npos) << out;
}

namespace {

TEST(CliSymbolic, ScenarioCheckRefusesATaskRimpSymbolicWouldRefuse) {
  // The loader accepts any string as the task; the check runs the symbolic translator too, so a
  // formula naming an unknown region fails here, before any process is started (run.sh checks).
  std::ifstream in(RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("task: F(grasp_1 && F release_1_r1)");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("task: F(grasp_1 && F release_1_r1)").size(), "task: F(grasp_1 && F release_1_r9)");
  const std::string file = ::testing::TempDir() + "/rimp_bad_task.yaml";
  { std::ofstream(file) << text; }
  const std::string err = ::testing::TempDir() + "/rimp_bad_task.err";
  rimp::test::Child cli("/bin/bash", {"-c", "exec \"$0\" scenario check \"$1\" 2>\"$2\"", kCli, file, err}, envFor(43));
  const auto rc = cli.waitExit(30s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 2);
  const std::string message = slurp(err);
  EXPECT_NE(message.find("rimp_bad_task.yaml: task:"), std::string::npos) << message;
  EXPECT_NE(message.find("unknown region 'r9'"), std::string::npos) << message;
  const auto [ok, out] = runCli({"scenario", "check", RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml"}, 43, "check_ok");
  EXPECT_EQ(ok, 0) << out;
}

}  // namespace
