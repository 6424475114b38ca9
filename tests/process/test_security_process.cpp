// The secure profile (DDS Security: PKI-DH, AES-GCM-GMAC, Access-Permissions) with the real
// processes, each test on its own domain with a PKI of its own from deploy/security/make_pki.sh:
// the paper's rotation through deploy/run.sh --secure, a participant without credentials that
// sees and injects nothing, an authenticated participant refused the cmd_vel writer, and a
// tampered permissions file refused at start.
#include "process_util.hpp"
#include "rimp/dds/security.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace rd = rimp::dds;
namespace msg = rimp::msg;
using namespace std::chrono_literals;

namespace {

using rimp::test::slurp;
using rimp::test::spinUntil;

const std::string kScene = RIMP_SOURCE_DIR "/tests/process/data/sim_drive.yaml";
const std::string kSingle = RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml";

// A fresh PKI (CA, identities, signed documents) for one test.
std::string makePki(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/rimp-pki-" + name;
  std::filesystem::remove_all(dir);
  const std::string log = dir + ".log";
  rimp::test::Child make("/bin/bash", {RIMP_SOURCE_DIR "/deploy/security/make_pki.sh", dir}, {}, log);
  const auto rc = make.waitExit(60s);
  if (!rc || *rc != 0) ADD_FAILURE() << "make_pki.sh failed: " << slurp(log);
  return dir;
}

// A child's environment under the secure profile with that PKI.
std::vector<std::string> secureEnv(int domain, const std::string& pki) {
  auto env = rimp::test::envFor(domain);
  env.push_back("RIMP_DDS_PROFILE=secure");
  env.push_back("RIMP_SECURITY_DIR=" + pki);
  return env;
}

// The test's own authenticated participant, as `identity` of the PKI.
rd::DdsSettings secureSettings(int domain, const std::string& pki, const std::string& identity) {
  auto s = rimp::test::settingsFor(domain);
  s.profile = "secure";
  s.secure = true;
  s.security_dir = pki;
  s.security_identity = identity;
  return s;
}

// Spins both nodes for `period` (nothing is expected to happen).
void spinBoth(rd::Node& a, rd::Node& b, std::chrono::milliseconds period) {
  const auto end = std::chrono::steady_clock::now() + period;
  while (std::chrono::steady_clock::now() < end) {
    a.spinOnce(2ms);
    b.spinOnce(2ms);
  }
}

// What an authenticated observer sees of the simulator.
struct SimWatcher {
  explicit SimWatcher(rd::Node& node) {
    node.subscribe(rd::topics::kNodeStatus, std::function<void(const msg::NodeStatus&)>([this](const msg::NodeStatus& s) {
      if (s.node() == "rimp-sim" && (s.state() == msg::NODE_READY || s.state() == msg::NODE_ACTIVE)) sim_ready = true;
    }));
    node.subscribe(rd::topics::kClock, std::function<void(const msg::SimClock& c)>([this](const msg::SimClock& c) {
      ++clocks;
      max_step = std::max<std::uint64_t>(max_step, c.step());
    }));
  }
  bool sim_ready{false};
  int clocks{0};
  std::uint64_t max_step{0};
};

}  // namespace

TEST(SecureProfile, AParticipantWithoutCredentialsDiscoversAndInjectsNothing) {
  const int domain = 151;
  const std::string pki = makePki("intruder");
  rimp::test::Child sim(RIMP_SIM_EXE, {kScene}, secureEnv(domain, pki));
#ifdef RIMP_SYMBOLIC_EXE
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle}, secureEnv(domain, pki));
#endif
  // An authenticated observer: it must see the run (else the test proves nothing).
  rd::Node observer("test-observer", secureSettings(domain, pki, "observer"));
  SimWatcher watch(observer);
  std::vector<msg::SymbolicAction> actions;
  observer.subscribe(rd::topics::kAction, std::function<void(const msg::SymbolicAction&)>(
                                              [&](const msg::SymbolicAction& a) { actions.push_back(a); }));
  ASSERT_TRUE(spinUntil(observer, [&] { return watch.sim_ready && watch.clocks > 0; }, 30000ms))
      << "the authenticated observer never saw rimp-sim";
#ifdef RIMP_SYMBOLIC_EXE
  ASSERT_TRUE(spinUntil(observer, [&] { return actions.size() == 1; }, 30000ms)) << "no first action from rimp-symbolic";
#endif

  // The intruder: same domain, same ports, the plain loopback profile, no credentials.
  rd::Node intruder("rimp-reactive", rimp::test::settingsFor(domain));
  int states_seen = 0, statuses_seen = 0;
  auto state_reader = intruder.subscribe(rd::topics::kRobotState, std::function<void(const msg::RobotState&)>(
                                                                      [&](const msg::RobotState&) { ++states_seen; }));
  intruder.subscribe(rd::topics::kNodeStatus, std::function<void(const msg::NodeStatus&)>(
                                                  [&](const msg::NodeStatus&) { ++statuses_seen; }));
  auto cmd = intruder.createWriter(rd::topics::kCmdVel);
  auto result = intruder.createWriter(rd::topics::kResult);
  const auto end = std::chrono::steady_clock::now() + 4s;
  while (std::chrono::steady_clock::now() < end) {
    for (std::uint64_t k = 0; k < 20; ++k) {  // a command for each of the first steps
      msg::VelocityCommand c;
      c.step(k);
      c.v(0.5);
      c.omega(0.0);
      cmd->publish(c);
    }
    msg::ActionResult forged;  // "GraspObject(1) succeeded", with no grasp
    forged.action_id(1);
    forged.outcome(msg::OUTCOME_SUCCEEDED);
    forged.reason(msg::FAILURE_NONE);
    result->publish(forged);
    spinBoth(intruder, observer, 100ms);
  }
  EXPECT_EQ(rd::Node::matchedReaders(cmd->raw()), 0) << "a secure reader matched the intruder's cmd_vel";
  EXPECT_EQ(rd::Node::matchedReaders(result->raw()), 0) << "a secure reader matched the intruder's task/result";
  EXPECT_EQ(rd::Node::matchedWriters(state_reader), 0);
  EXPECT_EQ(states_seen, 0) << "the intruder read robot/state";
  EXPECT_EQ(statuses_seen, 0) << "the intruder read node/status";
  // Nothing it wrote took effect: time did not move, the task did not advance.
  EXPECT_EQ(watch.max_step, 0u) << "rimp-sim stepped on the intruder's commands";
  EXPECT_GT(watch.clocks, 0);
#ifdef RIMP_SYMBOLIC_EXE
  EXPECT_EQ(actions.size(), 1u) << "rimp-symbolic acted on the forged result";
  symbolic.signal(SIGTERM);
  EXPECT_EQ(symbolic.waitExit(10s).value_or(-1), 0);
#endif
  sim.signal(SIGTERM);
  EXPECT_EQ(sim.waitExit(10s).value_or(-1), 0);
}

TEST(SecureProfile, AnAuthenticatedParticipantWithoutWritePermissionCannotWriteCmdVel) {
  const int domain = 152;
  const std::string pki = makePki("no-write");
  rimp::test::Child sim(RIMP_SIM_EXE, {kScene}, secureEnv(domain, pki));
  rd::Node observer("test-observer", secureSettings(domain, pki, "observer"));
  SimWatcher watch(observer);
  ASSERT_TRUE(spinUntil(observer, [&] { return watch.sim_ready && watch.clocks > 0; }, 30000ms))
      << "the authenticated observer never saw rimp-sim";
  // Authenticated, but its permissions grant no publish on cmd_vel: the writer is refused,
  // with the reason.
  try {
    observer.createWriter(rd::topics::kCmdVel);
    ADD_FAILURE() << "the observer identity got a cmd_vel writer";
  } catch (const rd::DdsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rt/rimp/robot/cmd_vel"), std::string::npos) << what;
    EXPECT_NE(what.find(pki + "/observer/permissions.smime"), std::string::npos) << what;
  }
  // So is the CLI (rimp pub runs as the observer under the secure profile): exit 2, the reason.
  const std::string err = ::testing::TempDir() + "/rimp-pub-secure.err";
  rimp::test::Child pub("/bin/sh", {"-c", std::string(RIMP_CLI_EXE) + " pub cmd_vel 0.5 0 --duration 2 2>" + err},
                        secureEnv(domain, pki));
  const auto rc = pub.waitExit(30s);
  ASSERT_TRUE(rc.has_value());
  EXPECT_NE(*rc, 0);
  EXPECT_NE(slurp(err).find("do not allow publishing"), std::string::npos) << slurp(err);
  spinUntil(observer, [] { return false; }, 1000ms);
  EXPECT_EQ(watch.max_step, 0u) << "rimp-sim stepped without its controller";

  // The permission is what stops it: the reactive identity may write cmd_vel, and the
  // simulator steps on its commands.
  rd::Node controller("rimp-reactive", secureSettings(domain, pki, "reactive"));
  auto cmd = controller.createWriter(rd::topics::kCmdVel);
  controller.subscribe(rd::topics::kRobotState, std::function<void(const msg::RobotState&)>([&](const msg::RobotState& s) {
    msg::VelocityCommand c;
    c.step(s.step());
    c.v(0.2);
    c.omega(0.0);
    cmd->publish(c);
  }));
  const auto end = std::chrono::steady_clock::now() + 30s;
  while (watch.max_step < 20 && std::chrono::steady_clock::now() < end) spinBoth(controller, observer, 20ms);
  EXPECT_GE(watch.max_step, 20u) << "the reactive identity could not drive rimp-sim";
  sim.signal(SIGTERM);
  EXPECT_EQ(sim.waitExit(10s).value_or(-1), 0);
}

TEST(SecureProfile, ATamperedPermissionsFileIsRefusedAtStartNamingTheFile) {
  const std::string pki = makePki("tampered");
  const std::string file = pki + "/sim/permissions.smime";
  {
    // Grant rimp-sim cmd_vel too: the content changes, the signature stays.
    std::string text = slurp(file);
    const std::string from = "<topic>rt/rimp/robot/state</topic>";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), "<topic>rt/rimp/robot/cmd_vel</topic>");
    std::ofstream(file) << text;
  }
  const std::string err = ::testing::TempDir() + "/rimp-sim-tampered.err";
  rimp::test::Child sim("/bin/sh", {"-c", std::string(RIMP_SIM_EXE) + " " + kScene + " 2>" + err}, secureEnv(153, pki));
  const auto rc = sim.waitExit(30s);
  ASSERT_TRUE(rc.has_value()) << "rimp-sim kept running on a tampered permissions file";
  EXPECT_EQ(*rc, 2);
  const std::string text = slurp(err);
  EXPECT_NE(text.find(file), std::string::npos) << text;
  EXPECT_NE(text.find("signature does not verify"), std::string::npos) << text;

  // Without any PKI folder the message says how to make one.
  const std::string err2 = ::testing::TempDir() + "/rimp-sim-no-pki.err";
  rimp::test::Child sim2("/bin/sh", {"-c", std::string(RIMP_SIM_EXE) + " " + kScene + " 2>" + err2},
                         secureEnv(153, ::testing::TempDir() + "/rimp-no-such-pki"));
  EXPECT_EQ(sim2.waitExit(30s).value_or(-1), 2);
  EXPECT_NE(slurp(err2).find("make_pki.sh"), std::string::npos) << slurp(err2);
}

#ifdef RIMP_BINARY_DIR
namespace {

// deploy/run.sh --secure: its own PKI in the run folder, every process authenticated.
void runSecure(const std::string& scenario) {
  const std::string out = ::testing::TempDir() + "/rimp-run-secure-" + scenario;
  std::filesystem::remove_all(out);
  auto env = rimp::test::envForRun();
  env.push_back("RIMP_BUILD_DIR=" RIMP_BINARY_DIR);
  env.push_back("RIMP_SECURITY_DIR=");  // run.sh makes the PKI
  rimp::test::Child run("/bin/bash",
                        {RIMP_SOURCE_DIR "/deploy/run.sh", RIMP_SOURCE_DIR "/deploy/scenarios/" + scenario + ".yaml",
                         "--secure", "--time-limit", "900", "--out", out},
                        env, out + ".stdout");
  const auto rc = run.waitExit(std::chrono::seconds(RIMP_RUN_BUDGET));
  ASSERT_TRUE(rc.has_value()) << scenario << " under secure did not finish: " << slurp(out + ".stdout");
  EXPECT_EQ(*rc, 0) << slurp(out + ".stdout");
  const auto outcome = nlohmann::json::parse(slurp(out + "/outcome.json"));
  for (const auto& [process, code] : outcome.at("processes").items()) {
    EXPECT_EQ(code.get<int>(), 0) << process << " did not exit cleanly";
  }
  const auto summary = nlohmann::json::parse(slurp(out + "/summary.json"));
  EXPECT_EQ(summary.at("collisions").at("count").get<int>(), 0);
  // Every process ran authenticated, as its own identity.
  for (const auto& [log, identity] : std::vector<std::pair<std::string, std::string>>{
           {"rimp-sim", "sim"}, {"rimp-reactive", "reactive"}, {"rimp-symbolic", "symbolic"},
           {"rimp-informative", "informative"}}) {
    EXPECT_NE(slurp(out + "/" + log + ".log").find("DDS Security as '" + identity + "'"), std::string::npos)
        << log << ".log";
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/security/ca.pem"));
  // The recorder (quiet at info level), authenticated as `record`, got the run.
  EXPECT_GT(std::filesystem::file_size(out + "/recording.mcap"), 10000u);
}

}  // namespace

TEST(SecureProfile, RotationSucceedsThroughRunShUnderSecure) { runSecure("rotation"); }
TEST(SecureProfile, SingleObjectSucceedsThroughRunShUnderSecure) { runSecure("single_object"); }
#endif

#ifdef RIMP_BINARY_DIR
namespace {

// The README's two-host deployment on one machine: network namespaces A (10.231.0.1: rimp-sim,
// in the clear also the discovery server) and B (10.231.0.2: the three controllers) joined by a
// veth pair, built and torn down by tests/process/two_hosts.sh.
void twoHosts(const std::string& tag, bool secure) {
  if (::geteuid() != 0) GTEST_SKIP() << "network namespaces need root (CI runs as root)";
  const std::string out = ::testing::TempDir() + "/rimp-hosts-" + tag;
  std::filesystem::remove_all(out);
  const std::string a = "rimp-" + tag + "-a", b = "rimp-" + tag + "-b";
  const auto dropNamespaces = [&] {
    rimp::test::Child del("/bin/sh", {"-c", "ip netns del " + a + " 2>/dev/null; ip netns del " + b +
                                                " 2>/dev/null; ip link del rimp" + tag + "a 2>/dev/null; true"},
                          {});
    del.waitExit(10s);
  };
  dropNamespaces();  // a run killed on its timeout may have left them
  const std::string err = out + ".stderr";
  rimp::test::Child run("/bin/sh",
                        {"-c", "exec /bin/bash \"$@\" 2>" + err, "sh", RIMP_SOURCE_DIR "/tests/process/two_hosts.sh",
                         RIMP_BINARY_DIR, RIMP_SOURCE_DIR, out, tag, kSingle, secure ? "--secure" : ""},
                        {}, out + ".stdout");
  const auto rc = run.waitExit(std::chrono::seconds(RIMP_RUN_BUDGET));
  if (!rc) {
    run.signal(SIGTERM);  // its trap removes the namespaces
    run.waitExit(20s);
  }
  dropNamespaces();
  ASSERT_TRUE(rc.has_value()) << "single_object across two namespaces did not finish: " << slurp(err);
  if (*rc == 77) GTEST_SKIP() << "cannot make network namespaces here: " << slurp(err);
  ASSERT_EQ(*rc, 0) << slurp(err) << slurp(out + "/monitor.log");
  EXPECT_NE(slurp(out + "/monitor.log").find("task accomplished"), std::string::npos);
  const auto summary = nlohmann::json::parse(slurp(out + "/summary.json"));
  EXPECT_EQ(summary.at("collisions").at("count").get<int>(), 0);

  // The run crossed the veth: both directions carried the traffic between A and B.
  const auto stats = [&](const std::string& f) { return nlohmann::json::parse(slurp(out + "/" + f))[0].at("stats64"); };
  const auto va = stats("veth_a.json"), vb = stats("veth_b.json");
  EXPECT_GT(va.at("tx").at("bytes").get<double>(), 1e5) << va.dump();
  EXPECT_GT(va.at("rx").at("bytes").get<double>(), 1e5) << va.dump();
  // What A sent is what B received (the counters are read a moment apart while the
  // processes still run).
  EXPECT_NEAR(va.at("tx").at("packets").get<double>(), vb.at("rx").at("packets").get<double>(),
              0.02 * va.at("tx").at("packets").get<double>());
  // Each namespace has only its loopback and its end of the veth, and rimp bound nothing but
  // them (or the wildcard, which there means the same).
  for (const auto& [file, own] : std::vector<std::pair<std::string, std::string>>{{"sockets_a.txt", "10.231.0.1"},
                                                                                 {"sockets_b.txt", "10.231.0.2"}}) {
    std::istringstream lines(slurp(out + "/" + file));
    int sockets = 0;
    for (std::string line; std::getline(lines, line);) {
      std::istringstream fields(line);
      std::string state, rq, sq, local;
      fields >> state >> rq >> sq >> local;
      const std::string address = local.substr(0, local.rfind(':'));
      EXPECT_TRUE(address == own || address == "0.0.0.0" || address == "*" || address == "127.0.0.1" ||
                  address.rfind("239.255.0.", 0) == 0)
          << file << ": " << line;
      ++sockets;
    }
    EXPECT_GT(sockets, 3) << file;
  }
  // And nothing is left behind.
  rimp::test::Child list("/bin/sh", {"-c", "ip netns list"}, {}, out + ".netns");
  list.waitExit(10s);
  EXPECT_EQ(slurp(out + ".netns").find("rimp-" + tag), std::string::npos) << slurp(out + ".netns");
}

}  // namespace

TEST(SeveralHosts, SingleObjectAcrossTwoNamespacesWithADiscoveryServer) { twoHosts("tc", false); }
TEST(SeveralHosts, SingleObjectAcrossTwoNamespacesUnderSecure) { twoHosts("ts", true); }
#endif
