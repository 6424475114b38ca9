// The `rimp` command against a running rimp-sim: topics, echo, pub.
#include "process_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

using namespace std::chrono_literals;

namespace {

using rimp::test::envFor;
using rimp::test::settingsFor;
using rimp::test::slurp;
using rimp::test::spinUntil;

const std::string kSim = RIMP_SIM_EXE;
const std::string kCli = RIMP_CLI_EXE;
const std::string kScene = RIMP_SOURCE_DIR "/tests/process/data/sim_drive.yaml";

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

// ---- The command lines (CLI11): help, version, one-line refusals, range checks -------------------

namespace {

struct Outcome {
  int rc;
  std::string out, err;
};

// Runs EXE ARGS with stdout and stderr kept apart.
Outcome runExe(const std::string& exe, const std::vector<std::string>& args, const std::string& tag,
               std::vector<std::string> env = envFor(46)) {
  const std::string base = ::testing::TempDir() + "/rimp_cli_" + tag;
  std::vector<std::string> words{"-c", "exec \"$@\" 2>'" + base + ".err'", "bash", exe};
  words.insert(words.end(), args.begin(), args.end());
  rimp::test::Child child("/bin/bash", words, env, base + ".out");
  const auto rc = child.waitExit(60s);
  return {rc.value_or(-1), slurp(base + ".out"), slurp(base + ".err")};
}

int lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

struct HelpCase {
  std::vector<std::string> command;  // words before --help
  std::vector<std::string> options;  // each must be listed
};

const std::vector<HelpCase>& rimpCommands() {
  static const std::vector<HelpCase> cases{
      {{"topics"}, {"--timeout"}},
      {{"echo"}, {"TOPIC", "--count", "--timeout"}},
      {{"pub"}, {"cmd_vel", "gripper"}},
      {{"pub", "cmd_vel"}, {"V", "OMEGA", "--duration"}},
      {{"pub", "gripper"}, {"grasp|release", "ID", "--timeout"}},
      {{"scenario"}, {"check"}},
      {{"scenario", "check"}, {"FILE"}},
      {{"wait"}, {"NODE", "--timeout"}},
      {{"monitor"}, {"--time-limit", "--quiet", "--scenario"}},
      {{"record"}, {"--out", "--duration"}},
      {{"render"}, {"RUN", "--at", "--panels", "--per-row", "--out", "--scenario"}},
      {{"run"},
       {"SCENARIO", "--seed", "--realtime", "--time-limit", "--out", "--lan", "--discovery-server", "--randomize-truth",
        "--no-replan", "--no-informative"}},
      {{"batch"}, {"SCENARIO", "--runs", "--seed", "--out", "--no-replan", "--no-informative", "--compare"}},
      {{"task"}, {"explain"}},
      {{"task", "explain"}, {"SCENARIO"}},
      {{"ltl2ba"},
       {"FORMULA", "--hoa", "--spin", "--dot", "--task", "--objects", "--regions", "--stats", "--explain", "--max-states"}},
  };
  return cases;
}

}  // namespace

TEST(CliHelp, EverySubcommandListsItsOptionsAndExitsZero) {
  for (const auto& c : rimpCommands()) {
    auto args = c.command;
    args.push_back("--help");
    const auto r = runExe(kCli, args, "help");
    std::string name;
    for (const auto& w : c.command) name += w + " ";
    EXPECT_EQ(r.rc, 0) << name << r.err;
    for (const auto& o : c.options) EXPECT_NE(r.out.find(o), std::string::npos) << "rimp " << name << "--help lacks " << o << ":\n" << r.out;
    EXPECT_NE(r.out.find("--version"), std::string::npos) << name;
  }
}

TEST(CliHelp, TheTopLevelHelpListsEveryCommandAndOption) {
  const auto r = runExe(kCli, {"--help"}, "help_top");
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const auto& c : rimpCommands()) {
    for (const auto& w : c.command) EXPECT_NE(r.out.find("  " + c.command[0]), std::string::npos) << w;
    for (const auto& o : c.options) EXPECT_NE(r.out.find(o), std::string::npos) << "rimp --help lacks " << o << ":\n" << r.out;
  }
}

TEST(CliHelp, EveryExecutableListsItsOptionsAndExitsZero) {
  std::vector<std::pair<std::string, std::vector<std::string>>> exes{
      {kSim, {"SCENARIO", "--seed", "--realtime", "--time-limit", "--summary", "--randomize-truth"}}};
#ifdef RIMP_INFORMATIVE_EXE
  exes.push_back({RIMP_INFORMATIVE_EXE, {"SCENARIO", "--export-tree"}});
#endif
#ifdef RIMP_REACTIVE_EXE
  exes.push_back({RIMP_REACTIVE_EXE, {"SCENARIO", "--no-replan", "--no-informative"}});
#endif
#ifdef RIMP_SYMBOLIC_EXE
  exes.push_back({RIMP_SYMBOLIC_EXE, {"SCENARIO", "--state", "--max-states"}});
#endif
  for (const auto& [exe, options] : exes) {
    const auto r = runExe(exe, {"--help"}, "help_exe");
    EXPECT_EQ(r.rc, 0) << exe << r.err;
    for (const auto& o : options) EXPECT_NE(r.out.find(o), std::string::npos) << exe << " --help lacks " << o << ":\n" << r.out;
  }
}

TEST(CliVersion, OneVersionStringForEveryExecutableAndSubcommand) {
  const auto top = runExe(kCli, {"--version"}, "version");
  ASSERT_EQ(top.rc, 0) << top.err;
  ASSERT_EQ(top.out.rfind("rimp ", 0), 0u) << top.out;
  std::vector<std::string> exes{kSim};
#ifdef RIMP_INFORMATIVE_EXE
  exes.push_back(RIMP_INFORMATIVE_EXE);
#endif
#ifdef RIMP_REACTIVE_EXE
  exes.push_back(RIMP_REACTIVE_EXE);
#endif
#ifdef RIMP_SYMBOLIC_EXE
  exes.push_back(RIMP_SYMBOLIC_EXE);
#endif
  for (const auto& exe : exes) {
    const auto r = runExe(exe, {"--version"}, "version_exe");
    EXPECT_EQ(r.rc, 0) << exe;
    EXPECT_EQ(r.out, top.out) << exe;
  }
  for (const auto& c : rimpCommands()) {
    auto args = c.command;
    args.push_back("--version");
    const auto r = runExe(kCli, args, "version_sub");
    EXPECT_EQ(r.rc, 0) << args[0];
    EXPECT_EQ(r.out, top.out) << args[0];
  }
}

TEST(CliUsage, AnUnknownOrMalformedOptionGetsOneLineAndExitTwo) {
  const std::string scene = RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {kCli, {"frobnicate"}},
      {kCli, {}},
      {kCli, {"topics", "--bogus"}},
      {kCli, {"echo"}},
      {kCli, {"pub", "cmd_vel", "fast", "0"}},
      {kCli, {"pub", "gripper", "squeeze", "1"}},
      {kCli, {"ltl2ba", "--bogus", "a"}},
      {kCli, {"ltl2ba", "--hoa", "--dot", "a"}},
      {kCli, {"ltl2ba", "--objects", "x", "a"}},
      {kCli, {"render", "--per-row", "two", "somewhere"}},
      {kCli, {"scenario", "check"}},
      {kCli, {"run", scene, "--seed", "abc"}},
      {kCli, {"run", scene, "--bogus"}},  // passed through: run.sh refuses it in one line
      {kSim, {scene, "--bogus"}},
      {kSim, {}},
      {kSim, {scene, "--time-limit", "nan"}},
#ifdef RIMP_SYMBOLIC_EXE
      {RIMP_SYMBOLIC_EXE, {scene, "--max-states", "0"}},
#endif
#ifdef RIMP_REACTIVE_EXE
      {RIMP_REACTIVE_EXE, {scene, "--bogus"}},
#endif
#ifdef RIMP_INFORMATIVE_EXE
      {RIMP_INFORMATIVE_EXE, {scene, scene}},
#endif
  };
  for (const auto& [exe, args] : cases) {
    std::string words;
    for (const auto& a : args) words += a + " ";
    auto env = envFor(46);
    env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
    const auto r = runExe(exe, args, "usage", env);
    EXPECT_EQ(r.rc, 2) << exe << " " << words << r.err;
    EXPECT_EQ(lines(r.err), 1) << exe << " " << words << ":\n" << r.err;
  }
}

TEST(CliUsage, IntegersAreRangeCheckedNotTruncated) {
  const std::string scene = RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml";
  const auto grasp = runExe(kCli, {"pub", "gripper", "grasp", "4294967297"}, "range1");
  EXPECT_EQ(grasp.rc, 2);
  EXPECT_NE(grasp.err.find("out of range"), std::string::npos) << grasp.err;
  const auto seed = runExe(kSim, {scene, "--seed", "99999999999999999999999"}, "range2");
  EXPECT_EQ(seed.rc, 2);
  EXPECT_NE(seed.err.find("out of range"), std::string::npos) << seed.err;
  const auto negative = runExe(kSim, {scene, "--randomize-truth", "-1"}, "range3");
  EXPECT_EQ(negative.rc, 2);
  EXPECT_NE(negative.err.find("--randomize-truth"), std::string::npos) << negative.err;
  const auto count = runExe(kCli, {"echo", "robot/state", "--count", "99999999999999999999"}, "range4");
  EXPECT_EQ(count.rc, 2);
  EXPECT_NE(count.err.find("out of range"), std::string::npos) << count.err;
  const auto octal = runExe(kCli, {"ltl2ba", "--objects", "1,0x2", "F grasp_1"}, "range5");
  EXPECT_EQ(octal.rc, 2) << octal.out;
}

TEST(CliUsage, EveryExitTwoSaysWhatWasWrong) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"topics", "--timeout", "-1"}, "--timeout"},
      {{"pub", "cmd_vel", "1", "1", "--duration", "-1"}, "--duration"},
      {{"pub", "gripper", "grasp", "1", "--timeout", "0"}, "--timeout"},
      {{"wait", "rimp-sim", "--timeout", "-3"}, "--timeout"},
      {{"echo", "robot/state", "--timeout", "inf"}, "--timeout"},
      {{"monitor", "--time-limit", "1e400"}, "--time-limit"},
  };
  for (const auto& [args, option] : cases) {
    const auto r = runExe(kCli, args, "say");
    EXPECT_EQ(r.rc, 2) << args[0] << " " << option;
    EXPECT_NE(r.err.find(option), std::string::npos) << args[0] << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
  }
}

TEST(CliLtl2ba, TheStateLimitIsAClearErrorAndCanBeRaised) {
  std::string formula;
  for (int i = 0; i < 16; ++i) formula += (i ? " && F a" : "F a") + std::to_string(i);
  const auto r = runExe(kCli, {"ltl2ba", formula}, "limit");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("more than 10000 generalized automaton states"), std::string::npos) << r.err;
  const auto small = runExe(kCli, {"ltl2ba", "--max-states", "8", "F a0 && F a1 && F a2 && F a3"}, "limit2");
  EXPECT_EQ(small.rc, 1);
  EXPECT_NE(small.err.find("more than 8 "), std::string::npos) << small.err;
  const auto raised = runExe(kCli, {"ltl2ba", "--max-states", "100", "F a0 && F a1 && F a2 && F a3"}, "limit3");
  EXPECT_EQ(raised.rc, 0) << raised.err;
  EXPECT_NE(raised.out.find("HOA: v1"), std::string::npos);
}

// Translation must not pay for Fast DDS (issue 14). The process's own memory map is read while
// it writes the automaton: its stdout is a pipe of one page that the test does not drain until
// then, so the translation is done and every library it uses is mapped. rimp-dds, which links
// Fast DDS, shows libfastrtps the same way, so the check sees it when it is there.
namespace {

std::string mapsWhileWriting(const std::string& exe, const std::string& formula) {
  int fds[2];
  if (::pipe(fds) != 0) return "pipe failed";
  ::fcntl(fds[1], F_SETPIPE_SZ, 4096);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<std::string> words{exe, "ltl2ba", formula};
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (spawned != 0) return "spawn failed";
  // Blocked in write once the pipe is full: wait for the first bytes, then for the pipe to fill.
  pollfd p{fds[0], POLLIN, 0};
  ::poll(&p, 1, 30000);
  std::string maps;
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(20ms);
    const std::string stat = slurp("/proc/" + std::to_string(pid) + "/wchan");
    maps = slurp("/proc/" + std::to_string(pid) + "/maps");
    if (stat.find("pipe") != std::string::npos) break;
  }
  char buf[4096];
  while (::read(fds[0], buf, sizeof buf) > 0) {
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return maps;
}

}  // namespace

TEST(CliLtl2ba, TranslationLoadsNoDdsLibrary) {
  const std::string formula = "F a0 && F a1 && F a2 && F a3 && F a4 && F a5";  // an automaton of tens of kB
  const std::string front = mapsWhileWriting(kCli, formula);
  ASSERT_NE(front.find("r-xp"), std::string::npos) << "no memory map read: " << front;
  EXPECT_EQ(front.find("libfastrtps"), std::string::npos) << front;
  EXPECT_EQ(front.find("libfastcdr"), std::string::npos) << front;
  const std::string dds = mapsWhileWriting(RIMP_CLI_DDS_EXE, formula);
  ASSERT_NE(dds.find("r-xp"), std::string::npos) << "no memory map read: " << dds;
  EXPECT_NE(dds.find("libfastrtps"), std::string::npos) << dds;
}

// ---- deploy/run.sh: bad input is refused at once, with one line and exit 2 -----------------------

namespace {

Outcome runScript(const std::vector<std::string>& args, const std::string& tag, std::vector<std::string> env = envFor(47)) {
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  std::vector<std::string> words{RIMP_SOURCE_DIR "/deploy/run.sh"};
  words.insert(words.end(), args.begin(), args.end());
  return runExe("/bin/bash", words, tag, env);
}

}  // namespace

TEST(RunScriptInput, RefusesBadInputAtOnceWithOneLine) {
  const std::string scene = RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml";
  const std::string out = ::testing::TempDir() + "/rimp-run-refused";
  std::filesystem::remove_all(out);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{scene, "--time-limit", "0", "--out", out}, "--time-limit"},
      {{scene, "--time-limit", "0.000", "--out", out}, "--time-limit"},
      {{scene, "--seed", "99999999999999999999999", "--out", out}, "--seed"},
      {{scene, "--discovery-server", "notanaddress", "--out", out}, "IPv4:PORT"},
      {{scene, "--discovery-server", "10.0.0.300:11811", "--out", out}, "IPv4:PORT"},
      {{scene, "--bogus"}, "unknown argument '--bogus'"},
      {{"/no/such.yaml"}, "no scenario file"},
  };
  for (const auto& [args, what] : cases) {
    const auto r = runScript(args, "runsh");
    EXPECT_EQ(r.rc, 2) << what << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << "something was started for " << what;
  }
  for (const char* domain : {"233", "-1", "abc", "1e2"}) {
    auto env = envFor(47);
    env.push_back(std::string("RIMP_DOMAIN_ID=") + domain);
    const auto r = runScript({scene, "--out", out}, "runsh_domain", env);
    EXPECT_EQ(r.rc, 2) << domain << ": " << r.err;
    EXPECT_NE(r.err.find("RIMP_DOMAIN_ID='" + std::string(domain) + "'"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

// Two runs on one domain would see each other's processes. A run holds its domain's lock for its
// whole life; a run asked for a domain another holds refuses at once (exit 6) instead of joining it.
TEST(RunScriptInput, ADomainAnotherRunHoldsIsRefusedWithExitSix) {
  const std::string scene = RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml";
  const std::string locks = ::testing::TempDir() + "/rimp-run-locks-" + std::to_string(::getpid());
  const std::string out = ::testing::TempDir() + "/rimp-run-held";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(locks);
  const int fd = ::open((locks + "/domain-49.lock").c_str(), O_CREAT | O_RDWR, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // the test stands in for the other run
  auto env = envFor(49);
  env.push_back("RIMP_LOCK_DIR=" + locks);
  const auto r = runScript({scene, "--time-limit", "1", "--out", out}, "runsh_held", env);
  EXPECT_EQ(r.rc, 6) << r.err;
  EXPECT_NE(r.err.find("DDS domain 49 is in use by another rimp run"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << "a run was started on a held domain";
  ::close(fd);  // released: the same request now runs
  const auto ok = runScript({scene, "--time-limit", "1", "--out", out}, "runsh_free", env);
  EXPECT_EQ(ok.rc, 3) << ok.err;  // its 1 s time limit
  std::filesystem::remove_all(locks);
}

// The exit codes are named once (readonly EXIT_*), every exit uses a name, and the header lists
// every one of them with its number.
TEST(RunScriptInput, ItsExitCodesAreExactlyThoseItsHeaderLists) {
  const auto help = runScript({"--help"}, "runsh_help");
  ASSERT_EQ(help.rc, 0) << help.err;
  const std::string script = slurp(RIMP_SOURCE_DIR "/deploy/run.sh");
  const auto named = script.find("readonly EXIT_");
  ASSERT_NE(named, std::string::npos);
  std::istringstream defs(script.substr(named + 9, script.find('\n', named) - named - 9));
  std::string def;
  std::set<std::string> names;
  while (defs >> def) {
    const auto eq = def.find('=');
    ASSERT_NE(eq, std::string::npos) << def;
    names.insert(def.substr(0, eq));
    EXPECT_NE(help.out.find(def.substr(eq + 1) + " "), std::string::npos) << "header lacks code " << def;
  }
  EXPECT_GE(names.size(), 6u);
  std::istringstream in(script);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    for (auto at = line.find("exit "); at != std::string::npos; at = line.find("exit ", at + 1)) {
      if (line.find('#') != std::string::npos && line.find('#') < at) continue;  // a comment
      // A command `exit`, not the word in a message: at the start, or after ; { | & then else do.
      std::size_t before = line.find_last_not_of(' ', at == 0 ? 0 : at - 1);
      if (at > 0 && before != std::string::npos) {
        const std::string head = line.substr(0, before + 1);
        auto endsWith = [&](const std::string& w) {
          return head.size() >= w.size() && head.compare(head.size() - w.size(), w.size(), w) == 0;
        };
        if (std::string(";{|&").find(line[before]) == std::string::npos && !endsWith("then") && !endsWith("else") &&
            !endsWith("do"))
          continue;
      }
      std::string word = line.substr(at + 5);
      if (!word.empty() && word[0] == '"') word = word.substr(1);
      word = word.substr(0, word.find_first_of(" ;}|)\""));
      const bool ok = word == "0" || word == "$code" || word.rfind("$EXIT_", 0) == 0;
      EXPECT_TRUE(ok) << "run.sh:" << n << " exits with a bare '" << word << "': " << line;
      if (word.rfind("$EXIT_", 0) == 0) {
        EXPECT_TRUE(names.count(word.substr(1))) << "run.sh:" << n << " " << word;
      }
    }
  }
}

// `rimp run` uses the processes of the build it belongs to, whatever RIMP_BUILD_DIR says (issue
// 13: build-asan/services/cli/rimp ran build/'s processes). run.sh checks the executables before
// it looks at the output folder, so an occupied folder shows which build it used.
TEST(RunScriptInput, RimpRunUsesTheProcessesOfItsOwnBuild) {
  const std::string out = ::testing::TempDir() + "/rimp-run-own-build";
  std::filesystem::create_directories(out);
  { std::ofstream(out + "/symbolic_state.json") << "{}"; }
  auto env = envFor(48);
  env.push_back("RIMP_BUILD_DIR=/nonexistent-build");
  const auto r = runExe(kCli, {"run", RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml", "--out", out}, "own_build", env);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_EQ(r.err.find("/nonexistent-build"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is not empty"), std::string::npos) << r.err;
  std::filesystem::remove_all(out);
}
