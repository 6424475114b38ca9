// The paper's scenarios end to end: deploy/run.sh starts the four processes (and the
// recorder) on a free domain run.sh takes (and locks), loopback profile, lockstep; the run's folder is
// then checked: the outcome, zero collisions, the replanning condition each case is built
// for, a clean exit of every process, nothing left in /dev/shm.
#include "process_util.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

using namespace std::chrono_literals;

namespace {

using rimp::test::slurp;
using rimp::test::spinUntil;

struct Expectation {
  const char* scenario;
  int exit_code;                        // 0 accomplished, 1 infeasible
  std::vector<std::string> log_has;     // in rimp-reactive.log
  std::vector<std::string> log_lacks;
};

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
  std::filesystem::remove_all(out);  // run.sh refuses a folder holding an earlier run
  const auto shm_before = rimp::test::fastddsShm();
  auto env = rimp::test::envForRun();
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
        Expectation{"single_object", 0, {"succeeded"}, {}},
        Expectation{"replan_hidden", 0, {"replan (i)"}, {"replan (ii)", "replan (iii)"}},
        Expectation{"replan_mean", 0, {"replan (ii)"}, {"replan (i)", "replan (iii)"}},
        Expectation{"replan_waypoint", 0, {"replan (iii)"}, {"replan (i)", "replan (ii)"}},
        Expectation{"failure_small_range", 1, {"cannot localize"}, {}},
        Expectation{"failure_large_range", 0, {"succeeded"}, {}},
        Expectation{"rotation", 0, {"Fix mode"}, {}}),
    [](const ::testing::TestParamInfo<Expectation>& info) { return std::string(info.param.scenario); });

namespace {

TEST(RunScript, RefusesAnOutputFolderThatHoldsAnEarlierRun) {
  // An old run's task state would make rimp-symbolic resume it, and its recording would be lost.
  const std::string out = ::testing::TempDir() + "/rimp-run-occupied";
  std::filesystem::create_directories(out);
  { std::ofstream(out + "/symbolic_state.json") << "{}"; }
  auto env = rimp::test::envForRun();
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  const std::string err = out + ".stderr";
  rimp::test::Child run("/bin/bash",
                        {"-c", "exec /bin/bash \"$0\" \"$@\" 2>" + err, RIMP_SOURCE_DIR "/deploy/run.sh",
                         RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml", "--out", out},
                        env);
  const auto rc = run.waitExit(60s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 2);
  EXPECT_NE(slurp(err).find("is not empty"), std::string::npos) << slurp(err);
  EXPECT_FALSE(std::filesystem::exists(out + "/recording.mcap"));  // nothing was started
  std::filesystem::remove_all(out);
}

TEST(BatchScript, CompareRunsTheFullSystemAndBothBaselinesOnTheSameSeeds) {
  const std::string out = ::testing::TempDir() + "/rimp-batch-compare";
  std::filesystem::remove_all(out);
  auto env = rimp::test::envForRun();
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  rimp::test::Child batch("/bin/bash",
                          {RIMP_SOURCE_DIR "/deploy/batch.sh", RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml",
                           "--runs", "1", "--seed", "3", "--compare", "--out", out},
                          env, out + ".stdout");
  const auto rc = batch.waitExit(3 * kRunBudget);
  ASSERT_TRUE(rc.has_value()) << slurp(out + ".stdout");
  ASSERT_EQ(*rc, 0) << slurp(out + ".stdout");
  const auto result = nlohmann::json::parse(slurp(out + "/batch.json"));
  const auto& modes = result.at("modes");
  ASSERT_EQ(modes.size(), 3u) << result.dump();
  for (const char* mode : {"full", "no-replan", "no-informative"}) {
    ASSERT_TRUE(modes.contains(mode)) << mode;
    const auto& rows = modes.at(mode).at("rows");
    ASSERT_EQ(rows.size(), 1u) << mode;
    EXPECT_EQ(rows[0].at("seed").get<int>(), 3);
    EXPECT_EQ(rows[0].at("collisions").get<int>(), 0) << mode;
    EXPECT_EQ(nlohmann::json::parse(slurp(out + "/" + mode + "/run-3/outcome.json")).at("mode").get<std::string>(),
              std::string(mode) == "full" ? "full" : "--" + std::string(mode));
  }
  EXPECT_EQ(modes.at("full").at("accomplished").get<int>(), 1);
  // The baselines really ran without what they switch off.
  const std::string informative_off = slurp(out + "/no-informative/run-3/rimp-reactive.log");
  EXPECT_NE(informative_off.find("without informative planning"), std::string::npos);
  EXPECT_EQ(informative_off.find("plan request"), std::string::npos);
  const std::string replan_off = slurp(out + "/no-replan/run-3/rimp-reactive.log");
  EXPECT_NE(replan_off.find("baseline mode: no replanning"), std::string::npos);
  // Replans by condition (i, ii, iii, stall): none without replanning.
  int no_replan_replans = 0;
  for (const auto& [condition, count] : modes.at("no-replan").at("replans").items()) no_replan_replans += count.get<int>();
  EXPECT_EQ(no_replan_replans, 0) << modes.at("no-replan").at("replans").dump();
  // The table names every mode.
  const std::string table = slurp(out + ".stdout");
  for (const char* mode : {"full", "no-replan", "no-informative"}) EXPECT_NE(table.find(mode), std::string::npos);
}

}  // namespace

namespace {

nlohmann::json runOnce(const std::string& name, int seed) {
  const std::string out = ::testing::TempDir() + "/rimp-run-" + name;
  std::filesystem::remove_all(out);
  auto env = rimp::test::envForRun();
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  rimp::test::Child run("/bin/bash",
                        {RIMP_SOURCE_DIR "/deploy/run.sh", RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml",
                         "--seed", std::to_string(seed), "--out", out},
                        env, out + ".stdout");
  const auto rc = run.waitExit(kRunBudget);
  if (!rc || *rc != 0) ADD_FAILURE() << name << ": run failed: " << slurp(out + ".stdout");
  return nlohmann::json::parse(slurp(out + "/summary.json"));
}

TEST(Determinism, TheSameSeedGivesTheSameRunAndAnotherSeedAnother) {
  // In lockstep sim time stands still while processes exchange messages, so neither message
  // latency nor machine load changes a run: the same seed must give the same trajectory.
  const auto a = runOnce("determinism-a", 5);
  const auto b = runOnce("determinism-b", 5);
  const auto c = runOnce("determinism-c", 6);
  EXPECT_EQ(a.at("sim_time"), b.at("sim_time"));
  EXPECT_EQ(a.at("path_length"), b.at("path_length"));
  EXPECT_EQ(a.at("final_pose"), b.at("final_pose"));
  EXPECT_EQ(a.at("steps"), b.at("steps"));
  EXPECT_NE(a.at("path_length"), c.at("path_length"));  // the seed drives the sensor noise
}

}  // namespace

namespace {

TEST(RunScript, ATimeLimitEndsTheRunWithExitThreeAndEveryProcessStopped) {
  // The simulator holds at its limit; the monitor must see that time and stop the run.
  const std::string out = ::testing::TempDir() + "/rimp-run-time-limit";
  std::filesystem::remove_all(out);
  const auto shm_before = rimp::test::fastddsShm();
  auto env = rimp::test::envForRun();
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  rimp::test::Child run("/bin/bash",
                        {RIMP_SOURCE_DIR "/deploy/run.sh", RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml",
                         "--time-limit", "20", "--out", out},
                        env, out + ".stdout");
  const auto rc = run.waitExit(kRunBudget);
  ASSERT_TRUE(rc.has_value()) << "run.sh did not end at its time limit: " << slurp(out + ".stdout");
  EXPECT_EQ(*rc, 3) << slurp(out + ".stdout");
  const auto outcome = nlohmann::json::parse(slurp(out + "/outcome.json"));
  EXPECT_EQ(outcome.at("outcome").get<std::string>(), "time_limit");
  for (const auto& [process, code] : outcome.at("processes").items()) EXPECT_EQ(code.get<int>(), 0) << process;
  const auto summary = nlohmann::json::parse(slurp(out + "/summary.json"));
  EXPECT_NEAR(summary.at("sim_time").get<double>(), 20.0, 1e-6);
  EXPECT_EQ(rimp::test::fastddsShm(), shm_before);
}

// Issue 10 item 8: without --time-limit the scenario's own sim.time_limit holds (run.sh passed
// 600 whatever the scenario said).
TEST(RunScript, TheScenariosOwnTimeLimitIsTheDefault) {
  const std::string out = ::testing::TempDir() + "/rimp-run-own-limit";
  std::filesystem::remove_all(out);
  const std::string scene = ::testing::TempDir() + "/rimp_own_limit.yaml";
  {
    std::ofstream(scene) << slurp(RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml") << "\nsim:\n  time_limit: 12\n";
  }
  auto env = rimp::test::envForRun();
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  rimp::test::Child run("/bin/bash", {RIMP_SOURCE_DIR "/deploy/run.sh", scene, "--out", out}, env, out + ".stdout");
  const auto rc = run.waitExit(kRunBudget);
  ASSERT_TRUE(rc.has_value()) << slurp(out + ".stdout");
  EXPECT_EQ(*rc, 3) << slurp(out + ".stdout");
  const auto summary = nlohmann::json::parse(slurp(out + "/summary.json"));
  EXPECT_NEAR(summary.at("sim_time").get<double>(), 12.0, 1e-6);
}

}  // namespace

namespace {

// The pid of the child of `parent` whose command name is `name`, or -1.
pid_t childNamed(pid_t parent, const std::string& name) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = entry.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = slurp(entry.path().string() + "/stat");
    const auto open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && stat.substr(open + 1, close - open - 1) == name.substr(0, 15)) {
      return static_cast<pid_t>(std::stol(entry.path().filename().string()));
    }
  }
  return -1;
}

// Issue 12: a run whose simulator crashed was reported "accomplished" with exit 0. Now the run
// ends as soon as a process dies, with exit 5 and outcome process_failed.
TEST(RunScript, ARunWhoseSimulatorDiesIsAProcessFailure) {
  const std::string out = ::testing::TempDir() + "/rimp-run-sim-dies";
  std::filesystem::remove_all(out);
  auto env = rimp::test::envForRun();
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  // Real time, so the task is still going when the simulator is killed.
  rimp::test::Child run("/bin/bash",
                        {"-c", "exec /bin/bash \"$0\" \"$@\" 2>'" + out + ".stderr'", RIMP_SOURCE_DIR "/deploy/run.sh",
                         RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml", "--realtime", "--out", out},
                        env, out + ".stdout");
  pid_t sim = -1;
  for (int i = 0; i < 600 && (sim < 0 || childNamed(run.pid(), "rimp-symbolic") < 0); ++i) {
    sim = childNamed(run.pid(), "rimp-sim");
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_GT(sim, 0) << slurp(out + ".stdout");
  ASSERT_GT(childNamed(run.pid(), "rimp-symbolic"), 0) << slurp(out + ".stdout");
  std::this_thread::sleep_for(1s);
  ::kill(sim, SIGKILL);
  const auto rc = run.waitExit(kRunBudget);
  ASSERT_TRUE(rc.has_value()) << "run.sh did not end after its simulator died";
  EXPECT_EQ(*rc, 5) << slurp(out + ".stdout") << slurp(out + ".stderr");
  const auto outcome = nlohmann::json::parse(slurp(out + "/outcome.json"));
  EXPECT_EQ(outcome.at("outcome").get<std::string>(), "process_failed");
  EXPECT_EQ(outcome.at("processes").at("rimp-sim").get<int>(), 128 + SIGKILL);
  EXPECT_NE(slurp(out + ".stderr").find("rimp-sim died during the run"), std::string::npos) << slurp(out + ".stderr");
  EXPECT_EQ(slurp(out + ".stdout").find("accomplished"), std::string::npos) << slurp(out + ".stdout");
}

}  // namespace
