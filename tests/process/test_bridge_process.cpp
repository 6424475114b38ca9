// `rimp bridge` as a process: rimp-sim driven by `rimp pub cmd_vel`, the bridge on a free port,
// and Foxglove's own WebSocket client (tools/bridge-check: @foxglove/ws-protocol over ws)
// subscribing to robot/state and the scene, decoding the CDR with the advertised omgidl schema
// and the scene as foxglove.SceneUpdate JSON. Own DDS domain (76), loopback profile.
#include "rimp/dds/node.hpp"  // before process_util.hpp, which may not include it
#include "process_util.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

namespace fs = std::filesystem;
using rimp::test::Child;
using rimp::test::envFor;

namespace {

using rimp::test::slurp;
using rimp::test::spinUntil;
constexpr int kDomain = 76;
const std::string kScenario = RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml";

/// Waits for the bridge's "listening on ws://..." line in its stdout file; "" on time-out.
std::string waitForUrl(const fs::path& out, Child& bridge) {
  const std::regex url("ws://[0-9.]+:[0-9]+");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline && bridge.running()) {
    std::smatch m;
    const std::string text = slurp(out.string());
    if (std::regex_search(text, m, url)) return m.str();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return "";
}

int runShell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}
}  // namespace

TEST(BridgeProcess, FoxgloveClientDecodesRobotStateAndTheScene) {
  const std::string node_exe = RIMP_NODE;
  ASSERT_FALSE(node_exe.empty()) << "node was not found when this build was configured: run deploy/setup.sh, then configure again";
  const fs::path dir = fs::temp_directory_path() / ("rimp_test_bridge_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Child sim(RIMP_SIM_EXE, {kScenario}, envFor(kDomain));
  ASSERT_TRUE(sim.started());
  Child bridge(RIMP_CLI_EXE, {"bridge", "--port", "0", "--scenario", kScenario}, envFor(kDomain),
               (dir / "bridge.out").string());
  ASSERT_TRUE(bridge.started());
  const std::string url = waitForUrl(dir / "bridge.out", bridge);
  ASSERT_FALSE(url.empty()) << "the bridge never said where it listens: " << slurp((dir / "bridge.out").string());
  EXPECT_EQ(url.rfind("ws://127.0.0.1:", 0), 0U) << "not on loopback by default: " << url;
  // Sim time only moves while a controller answers: drive for longer than the check needs.
  Child driver(RIMP_CLI_EXE, {"pub", "cmd_vel", "0.2", "0.1", "--duration", "60"}, envFor(kDomain));
  ASSERT_TRUE(driver.started());

  const fs::path report = dir / "check.json";
  const std::string cmd = node_exe + " " RIMP_BRIDGE_CHECK " --count 5 --timeout 40 " + url + " >" +
                          report.string() + " 2>" + (dir / "check.err").string();
  const int code = runShell(cmd);
  EXPECT_EQ(code, 0) << cmd << "\n" << slurp(report) << slurp(dir / "check.err");
  if (code == 0) {
    const auto j = nlohmann::json::parse(slurp(report));
    EXPECT_EQ(j.at("server"), "rimp bridge");
    EXPECT_EQ(j.at("channels").get<int>(), 18);  // 17 topics of the contract and the scene
    const auto& state = j.at("topics").at("rt/rimp/robot/state");
    EXPECT_GE(state.at("decoded").get<int>(), 5);  // it keeps counting until the scene has 5 too
    EXPECT_GT(state.at("first").at("header").at("seq").get<int>(), 0);
    EXPECT_TRUE(state.at("first").at("pose").at("x").is_number());
    const auto& scene = j.at("topics").at("rimp/scene");
    EXPECT_GE(scene.at("decoded").get<int>(), 5);
    std::set<std::string> ids;
    for (const auto& e : scene.at("first").at("entities")) ids.insert(e.get<std::string>());
    for (const char* id : {"workspace", "sensed_obstacles", "regions", "simulation_truth", "beliefs", "robot", "plan"})
      EXPECT_EQ(ids.count(id), 1U) << id;
  }
  // A client that asks for a topic the bridge does not have fails (the check can fail).
  EXPECT_EQ(runShell(node_exe + " " RIMP_BRIDGE_CHECK " --count 1 --timeout 3 --topic rt/rimp/no_such " + url +
                     " >/dev/null 2>&1"),
            1);

  driver.signal(SIGTERM);
  driver.waitExit(std::chrono::seconds(10));
  bridge.signal(SIGINT);
  const auto bridge_code = bridge.waitExit(std::chrono::seconds(10));
  ASSERT_TRUE(bridge_code.has_value()) << "the bridge did not stop on SIGINT";
  EXPECT_EQ(*bridge_code, 0);
  sim.signal(SIGTERM);
  sim.waitExit(std::chrono::seconds(10));
  fs::remove_all(dir);
}

TEST(BridgeProcess, RefusesABadAddressPortOrScenarioWithExit2) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"bridge", "--address", "localhost:1"}, {"bridge", "--port", "70000"},
        {"bridge", "--port", "x"}, {"bridge", "--scenario", "/nonexistent.yaml"}, {"bridge", "--frobnicate"}}) {
    Child c(RIMP_CLI_EXE, args, envFor(kDomain));
    ASSERT_TRUE(c.started());
    const auto code = c.waitExit(std::chrono::seconds(15));
    ASSERT_TRUE(code.has_value()) << args[1];
    EXPECT_EQ(*code, 2) << args[1];
  }
}
