// Every process validates what it receives (rimp/dds/validate.hpp): a malformed sample sent to
// rimp-sim, rimp-reactive, rimp-symbolic, rimp-informative or `rimp monitor` is rejected, counted
// in that process's NodeStatus.rejections, logged, and the process goes on serving. Plus: one
// DDS string that is not UTF-8 no longer ends `rimp echo` / `rimp record`.
#include "process_util.hpp"
#include "rimp/dds/convert.hpp"
#include "rimp/dds/node.hpp"

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace rd = rimp::dds;
namespace msg = rimp::msg;
using namespace std::chrono_literals;

namespace {

using rimp::test::envFor;
using rimp::test::settingsFor;
using rimp::test::slurp;
using rimp::test::spinUntil;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::string kSingle = RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml";
const std::string kDrive = RIMP_SOURCE_DIR "/tests/process/data/sim_drive.yaml";

// The latest NodeStatus of every process on the domain.
struct StatusWatch {
  explicit StatusWatch(rd::Node& node) {
    node.subscribe(rd::topics::kNodeStatus, std::function<void(const msg::NodeStatus&)>(
                                                [this](const msg::NodeStatus& s) { latest[s.node()] = s; }));
  }
  std::uint64_t rejected(const std::string& node, const std::string& topic, const std::string& reason) const {
    const auto it = latest.find(node);
    if (it == latest.end()) return 0;
    for (const auto& r : it->second.rejections())
      if (r.topic() == topic && r.reason() == reason) return r.count();
    return 0;
  }
  bool ready(const std::string& node) const {
    const auto it = latest.find(node);
    return it != latest.end() && (it->second.state() == msg::NODE_READY || it->second.state() == msg::NODE_ACTIVE);
  }
  std::map<std::string, msg::NodeStatus> latest;
};

// Waits until `reader`-side processes matched the writer (state QoS is volatile).
template <class W>
bool matched(rd::Node& node, const W& writer) {
  return spinUntil(node, [&] { return rd::Node::matchedReaders(writer->raw()) > 0; });
}

}  // namespace

TEST(ValidationProcess, SimRejectsBadCommandsCountsAndLogsThemAndStepsOn) {
  const int domain = 191;
  const std::string log = ::testing::TempDir() + "/validation_sim.log";
  const std::string summary = ::testing::TempDir() + "/validation_sim_summary.json";
  rimp::test::Child sim(RIMP_SIM_EXE, {kDrive, "--summary", summary}, envFor(domain), log);
  rd::Node node("test-controller", settingsFor(domain));
  StatusWatch status(node);
  std::map<std::uint64_t, msg::RobotState> states;
  std::map<std::uint64_t, msg::GripperResult> results;
  std::shared_ptr<rd::Writer<msg::VelocityCommand>> cmd;
  node.subscribe(rd::topics::kGripperResult, std::function<void(const msg::GripperResult&)>(
                                                 [&](const msg::GripperResult& r) { results[r.command_id()] = r; }));
  node.subscribe(rd::topics::kRobotState, std::function<void(const msg::RobotState&)>([&](const msg::RobotState& s) {
    states.emplace(s.step(), s);
    if (!cmd) return;
    msg::VelocityCommand c;
    c.step(s.step());
    // Step 0: NaN (rejected; the step is answered with zero velocity). Step 1: 1e308 (finite:
    // clamped to v_max, and logged). Then an ordinary drive.
    c.v(s.step() == 0 ? kNaN : s.step() == 1 ? 1e308 : 0.1);
    c.omega(0.0);
    cmd->publish(c);
  }));
  ASSERT_TRUE(spinUntil(node, [&] { return !states.empty(); })) << "no RobotState from rimp-sim";
  cmd = node.createWriter(rd::topics::kCmdVel);
  auto gripper = node.createWriter(rd::topics::kGripper);
  msg::GripperCommand g;
  g.command_id(1);
  g.action(static_cast<msg::GripperAction>(7));  // executed as RELEASE before validation
  g.object_id(1);
  gripper->publish(g);
  g.command_id(2);
  g.action(msg::GRIPPER_GRASP);
  g.object_id(5);  // the scene has one object
  gripper->publish(g);
  // A replay: header.seq 1 again from the same writer (written raw, Writer::publish numbers).
  g.command_id(3);
  g.object_id(1);
  g.header().seq(1);
  ASSERT_TRUE(gripper->raw()->write(&g));

  ASSERT_TRUE(spinUntil(node, [&] {
    return states.size() > 20 && results.count(1) && results.count(2) &&
           status.rejected("rimp-sim", "rt/rimp/robot/cmd_vel", "non_finite") >= 1 &&
           status.rejected("rimp-sim", "rt/rimp/robot/gripper", "bad_enum") == 1 &&
           status.rejected("rimp-sim", "rt/rimp/robot/gripper", "bad_id") == 1 &&
           status.rejected("rimp-sim", "rt/rimp/robot/gripper", "bad_seq") == 1;
  })) << "steps " << states.size() << ", results " << results.size();
  EXPECT_FALSE(results[1].accepted());
  EXPECT_NE(results[1].reason().find("action is 7"), std::string::npos) << results[1].reason();
  EXPECT_FALSE(results[2].accepted());
  EXPECT_NE(results[2].reason().find("object 5"), std::string::npos) << results[2].reason();
  EXPECT_FALSE(results.count(3)) << "a replayed command was answered";
  // Zero velocity for the NaN step, v_max for the huge one.
  ASSERT_TRUE(states.count(1) && states.count(2));
  EXPECT_EQ(states[1].v(), 0.0);
  EXPECT_EQ(states[2].v(), 0.5);
  EXPECT_EQ(states[2].gripper(), msg::GRIPPER_OPEN) << "the unknown gripper action was executed";

  sim.signal(SIGTERM);
  EXPECT_EQ(sim.waitExit(10s).value_or(-1), 0);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("rejected a sample on rt/rimp/robot/cmd_vel (non_finite): v is nan"), std::string::npos) << text;
  EXPECT_NE(text.find("rejected a sample on rt/rimp/robot/gripper (bad_enum)"), std::string::npos) << text;
  EXPECT_NE(text.find("rejected a sample on rt/rimp/robot/gripper (bad_seq)"), std::string::npos) << text;
  EXPECT_NE(text.find("step 1: clamped"), std::string::npos) << text;
  const auto j = nlohmann::json::parse(slurp(summary));
  EXPECT_GE(j.at("rejected_commands").get<int>(), 1);
}

#ifdef RIMP_REACTIVE_EXE
TEST(ValidationProcess, ReactiveRejectsBadSensorsAndActionsAndAnswersTheAction) {
  const int domain = 192;
  const std::string log = ::testing::TempDir() + "/validation_reactive.log";
  rimp::test::Child reactive(RIMP_REACTIVE_EXE, {kSingle}, envFor(domain), log);
  rd::Node peer("test-peer", settingsFor(domain));
  StatusWatch status(peer);
  std::map<std::uint64_t, msg::ActionResult> got;
  peer.subscribe(rd::topics::kResult, std::function<void(const msg::ActionResult&)>(
                                          [&](const msg::ActionResult& r) { got[r.action_id()] = r; }));
  auto actions = peer.createWriter(rd::topics::kAction);
  auto bundles = peer.createWriter(rd::topics::kSensorBundle);
  ASSERT_TRUE(matched(peer, bundles));
  msg::SymbolicAction a;
  a.action_id(1);
  a.kind(static_cast<msg::ActionKind>(9));
  a.object_id(1);
  actions->publish(a);
  // Two bundles, each valid but for one part: the rejection names the part and its field.
  msg::SensorBundle bad_state;
  bad_state.clock().dt(0.05);
  bad_state.scan().range_max(3.0f);
  bad_state.state().gripper(static_cast<msg::GripperState>(0xFFFFFFFFu));
  msg::SensorBundle bad_measurement = bad_state;
  bad_measurement.state().gripper(msg::GRIPPER_OPEN);
  msg::ObjectMeasurement y;
  y.object_id(1);
  y.covariance({0.01, 0.0, 0.0, kNaN});
  bad_measurement.objects().measurements().push_back(y);
  // The bundle is volatile: our writer may match rimp-reactive's reader before that reader
  // knows our writer, and samples sent then are lost (1 run in 5 on a loaded machine). So the
  // bad pair goes out again every half second until rejections show; each one sent counts.
  auto last_sent = std::chrono::steady_clock::now() - 1s;
  ASSERT_TRUE(spinUntil(peer, [&] {
    if (status.rejected("rimp-reactive", "rt/rimp/sensor/bundle", "bad_enum") == 0 &&
        std::chrono::steady_clock::now() - last_sent > 500ms) {
      bundles->publish(bad_state);
      bundles->publish(bad_measurement);
      last_sent = std::chrono::steady_clock::now();
    }
    return got.count(1) && status.rejected("rimp-reactive", "rt/rimp/task/action", "bad_enum") == 1 &&
           status.rejected("rimp-reactive", "rt/rimp/sensor/bundle", "bad_enum") >= 1 &&
           status.rejected("rimp-reactive", "rt/rimp/sensor/bundle", "non_finite") >= 1 &&
           // every bad pair that arrived is rejected part by part
           status.rejected("rimp-reactive", "rt/rimp/sensor/bundle", "bad_enum") ==
               status.rejected("rimp-reactive", "rt/rimp/sensor/bundle", "non_finite");
  }));
  EXPECT_EQ(got[1].reason(), msg::FAILURE_INVALID_ACTION);
  EXPECT_NE(got[1].message().find("kind is 9"), std::string::npos) << got[1].message();
  // It goes on serving: the next action is answered (unknown region, from its own check).
  a.action_id(2);
  a.kind(msg::ACTION_RELEASE_OBJECT);
  a.region("r9");
  actions->publish(a);
  ASSERT_TRUE(spinUntil(peer, [&] { return got.count(2); }));
  EXPECT_NE(got[2].message().find("r9"), std::string::npos) << got[2].message();
  reactive.signal(SIGTERM);
  EXPECT_EQ(reactive.waitExit(10s).value_or(-1), 0);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("rejected a sample on rt/rimp/sensor/bundle (non_finite): objects.measurements[0].covariance[3]"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("rejected a sample on rt/rimp/sensor/bundle (bad_enum): state.gripper is 4294967295"),
            std::string::npos)
      << text;
}
#endif

#ifdef RIMP_SYMBOLIC_EXE
TEST(ValidationProcess, SymbolicIgnoresForgedResultsAndBeliefsAndGoesOn) {
  const int domain = 193;
  const std::string log = ::testing::TempDir() + "/validation_symbolic.log";
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle}, envFor(domain), log);
  rd::Node peer("test-reactive", settingsFor(domain));
  StatusWatch status(peer);
  std::vector<msg::SymbolicAction> actions;
  peer.subscribe(rd::topics::kAction, std::function<void(const msg::SymbolicAction&)>(
                                          [&](const msg::SymbolicAction& a) { actions.push_back(a); }));
  auto results = peer.createWriter(rd::topics::kResult);
  auto beliefs = peer.createWriter(rd::topics::kBelief);
  ASSERT_TRUE(spinUntil(peer, [&] { return actions.size() == 1; })) << "no first action";
  msg::ActionResult r;
  r.action_id(actions[0].action_id());
  r.action_incarnation(actions[0].header().incarnation());  // a result names the action it answers
  r.outcome(static_cast<msg::ActionOutcome>(5));
  results->publish(r);
  msg::ObjectBelief b;
  b.object_id(1);
  b.covariance({1.0, 3.0, 3.0, 1.0});  // not a covariance
  beliefs->publish(b);
  b.object_id(2);  // single_object has one object
  b.covariance({1.0, 0.0, 0.0, 1.0});
  beliefs->publish(b);
  ASSERT_TRUE(spinUntil(peer, [&] {
    return status.rejected("rimp-symbolic", "rt/rimp/task/result", "bad_enum") == 1 &&
           status.rejected("rimp-symbolic", "rt/rimp/belief", "not_psd") == 1 &&
           status.rejected("rimp-symbolic", "rt/rimp/belief", "bad_id") == 1;
  }));
  EXPECT_EQ(actions.size(), 1u) << "a rejected result moved the automaton";
  // The run goes on: a valid result brings the next action.
  r.outcome(msg::OUTCOME_SUCCEEDED);
  r.reason(msg::FAILURE_NONE);
  results->publish(r);
  ASSERT_TRUE(spinUntil(peer, [&] { return actions.size() == 2; })) << "no second action";
  EXPECT_EQ(actions[1].kind(), msg::ACTION_RELEASE_OBJECT);
  symbolic.signal(SIGTERM);
  EXPECT_EQ(symbolic.waitExit(10s).value_or(-1), 0);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("rejected a sample on rt/rimp/task/result (bad_enum): outcome is 5"), std::string::npos) << text;
  EXPECT_NE(text.find("rejected a sample on rt/rimp/belief (not_psd)"), std::string::npos) << text;
}
#endif

#ifdef RIMP_INFORMATIVE_EXE
TEST(InformativeProcess_Validation, NanRequestIsAnsweredInvalidCountedLoggedAndTheNextPlanned) {
  const int domain = 194;
  const std::string log = ::testing::TempDir() + "/validation_informative.log";
  rimp::test::Child planner(RIMP_INFORMATIVE_EXE, {kSingle}, envFor(domain), log);
  rd::Node peer("test-reactive", settingsFor(domain));
  StatusWatch status(peer);
  std::map<std::uint64_t, msg::WaypointBundle> bundles;
  peer.subscribe(rd::topics::kWaypoints, std::function<void(const msg::WaypointBundle&)>(
                                             [&](const msg::WaypointBundle& b) { bundles[b.request_id()] = b; }));
  auto requests = peer.createWriter(rd::topics::kPlanRequest);
  msg::PlanRequest r;
  r.request_id(1);
  r.object_id(1);
  r.start(rd::toMsg(rimp::geometry::Vec2(kNaN, 1.0)));
  r.robot_radius(0.25);
  msg::ObjectPrior p;
  p.object_id(1);
  p.radius(0.25);
  p.mean(rd::toMsg(rimp::geometry::Vec2(2.8, 7.1)));
  p.covariance({0.6, 0.15, 0.15, 0.4});
  r.priors().push_back(p);
  r.world_map().boundary(rd::toMsg(rimp::geometry::Polygon{{0, 0}, {10, 0}, {10, 10}, {0, 10}}));
  requests->publish(r);
  ASSERT_TRUE(spinUntil(peer, [&] {
    return bundles.count(1) && status.rejected("rimp-informative", "rt/rimp/plan/request", "non_finite") == 1;
  }));
  EXPECT_EQ(bundles[1].outcome(), msg::PLAN_INVALID_REQUEST);
  EXPECT_NE(bundles[1].reason().find("start.x is nan"), std::string::npos) << bundles[1].reason();
  r.request_id(2);
  r.start(rd::toMsg(rimp::geometry::Vec2(1.0, 1.0)));
  requests->publish(r);
  ASSERT_TRUE(spinUntil(peer, [&] { return bundles.count(2); }));
  EXPECT_EQ(bundles[2].outcome(), msg::PLAN_FOUND) << bundles[2].reason();
  planner.signal(SIGTERM);
  EXPECT_EQ(planner.waitExit(10s).value_or(-1), 0);
  EXPECT_NE(slurp(log).find("rejected a sample on rt/rimp/plan/request (non_finite): start.x is nan"),
            std::string::npos);
}
#endif

TEST(ValidationProcess, MonitorIgnoresAMalformedTaskStatusCountsItAndEndsOnAValidOne) {
  const int domain = 195;
  const std::string out = ::testing::TempDir() + "/validation_monitor.out";
  rimp::test::Child monitor(RIMP_CLI_EXE, {"monitor", "--quiet"}, envFor(domain), out);
  rd::Node peer("test-symbolic", settingsFor(domain));
  StatusWatch status(peer);
  auto task = peer.createWriter(rd::topics::kTaskStatus);
  ASSERT_TRUE(spinUntil(peer, [&] { return status.ready("rimp-monitor") && rd::Node::matchedReaders(task->raw()) > 0; }))
      << "rimp monitor never reported ready";
  msg::TaskStatus s;
  s.phase(static_cast<msg::TaskPhase>(2 + 0x100));  // not TASK_ACCOMPLISHED (2), whatever a cast makes of it
  s.distance(0);
  task->publish(s);
  ASSERT_TRUE(spinUntil(peer, [&] { return status.rejected("rimp-monitor", "rt/rimp/task/status", "bad_enum") == 1; }));
  EXPECT_TRUE(monitor.running()) << "a malformed status ended the monitor";
  s.phase(msg::TASK_ACCOMPLISHED);
  task->publish(s);
  EXPECT_EQ(monitor.waitExit(20s).value_or(-1), 0);
  const std::string text = slurp(out);
  EXPECT_NE(text.find("rejected a sample on rt/rimp/task/status (bad_enum): phase is 258"), std::string::npos) << text;
  EXPECT_NE(text.find("task accomplished"), std::string::npos) << text;
}

TEST(ValidationProcess, EchoAndRecordKeepGoingOnAStringThatIsNotUtf8) {
  const int domain = 196;
  const std::string echo_out = ::testing::TempDir() + "/validation_echo.out";
  const std::string mcap = ::testing::TempDir() + "/validation_utf8.mcap";
  std::remove(mcap.c_str());
  rimp::test::Child echo(RIMP_CLI_EXE, {"echo", "task/result", "--count", "2", "--timeout", "30"}, envFor(domain),
                         echo_out);
  // The JSON form is the one that converts strings (the default CDR form keeps the bytes as sent).
  rimp::test::Child record(RIMP_CLI_EXE, {"record", "--json", "--out", mcap, "--duration", "5"}, envFor(domain));
  rd::Node peer("test-reactive", settingsFor(domain));
  auto results = peer.createWriter(rd::topics::kResult);
  // Both subscribe to task/result: two matched readers.
  ASSERT_TRUE(spinUntil(peer, [&] { return rd::Node::matchedReaders(results->raw()) >= 2; }));
  msg::ActionResult r;
  r.action_id(1);
  r.message("grip \xFF\xFE failed");
  results->publish(r);
  r.action_id(2);
  r.message("fine");
  results->publish(r);
  EXPECT_EQ(echo.waitExit(30s).value_or(-1), 0);
  const std::string text = slurp(echo_out);
  EXPECT_NE(text.find("grip \xEF\xBF\xBD\xEF\xBF\xBD failed"), std::string::npos) << text;
  EXPECT_NE(text.find("\"fine\""), std::string::npos) << text;
  // The recorder ends at its --duration, with exit 0 (1 was the failure on the bad string) and
  // both messages in the file.
  EXPECT_EQ(record.waitExit(30s).value_or(-1), 0);
  std::ifstream in(mcap, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(bytes.find("grip \xEF\xBF\xBD\xEF\xBF\xBD failed"), std::string::npos);
}

// The limits and the UTF-8 check through the real executables: `rimp scenario check` and
// rimp-sim exit 2 naming file:line:column, where `rays: 2000000000` used to pass the check and
// then keep rimp-sim at 100 % CPU, deaf to SIGINT, and a name that is not UTF-8 aborted it.
TEST(ValidationProcess, ScenarioLimitsAndNonUtf8NamesExitTwoWithLineAndColumn) {
  const std::string base = slurp(kDrive);
  struct Case {
    const char* tag;
    std::string from, to, expect;
  };
  const std::vector<Case> cases = {
      {"rays", "  rays: 36", "  rays: 2000000000", ":15:9: sensor.rays: is 2000000000; the limit is 10000"},
      {"dt", "  dt: 0.05", "  dt: 1e-300", ":31:7: sim.dt: is 1e-300 s; the smallest step is 0.0001 s"},
      {"utf8", "name: sim_drive", "name: \"sim\xFF" "drive\"", ":6:7: name: is not valid UTF-8 (byte 0xFF at offset 3)"},
  };
  for (const auto& c : cases) {
    std::string text = base;
    ASSERT_NE(text.find(c.from), std::string::npos) << c.from;
    text.replace(text.find(c.from), c.from.size(), c.to);
    const std::string file = ::testing::TempDir() + "/limit_" + c.tag + ".yaml";
    std::ofstream(file) << text;
    for (const std::string& exe : {std::string(RIMP_CLI_EXE) + " scenario check", std::string(RIMP_SIM_EXE)}) {
      const std::string err = file + ".err";
      rimp::test::Child child("/bin/sh", {"-c", exe + " " + file + " 2>" + err}, envFor(197));
      EXPECT_EQ(child.waitExit(20s).value_or(-1), 2) << exe << " " << c.tag;
      const std::string out = slurp(err);
      EXPECT_NE(out.find(file + c.expect), std::string::npos) << exe << " " << c.tag << ":\n" << out;
    }
  }
}

#if defined(RIMP_SYMBOLIC_EXE) && defined(RIMP_REACTIVE_EXE)
namespace {
// RobotState samples whose encapsulation (the payload's first two bytes) is no CDR
// representation: fastddsgen's deserialize() let Fast CDR's BadParamException escape on these.
class BadEncapsulation : public msg::SensorBundlePubSubType {
 public:
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    if (!msg::SensorBundlePubSubType::serialize(data, payload)) return false;
    payload->data[0] = 0x7f;
    payload->data[1] = 0x7f;
    return true;
  }
};
}  // namespace

TEST(ValidationProcess, ASampleWithABadEncapsulationIsDroppedAndTheReceiversLiveOn) {
  namespace fdds = eprosima::fastdds::dds;
  const int domain = 198;
  rimp::test::Child symbolic(RIMP_SYMBOLIC_EXE, {kSingle}, envFor(domain));
  rimp::test::Child reactive(RIMP_REACTIVE_EXE, {kSingle}, envFor(domain));
  rd::Node peer("test-peer", settingsFor(domain));
  StatusWatch status(peer);
  ASSERT_TRUE(spinUntil(peer, [&] { return status.ready("rimp-symbolic") && status.ready("rimp-reactive"); }));
  // A participant of its own: the type name is rimp's, the bytes are not.
  rd::Node evil("test-evil", settingsFor(domain));
  fdds::TypeSupport type(new BadEncapsulation());
  type->auto_fill_type_object(false);
  type->auto_fill_type_information(false);
  ASSERT_EQ(type.register_type(evil.participant()), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  // The bundle: both read it (rimp-reactive on the thread that receives it).
  fdds::Topic* topic = evil.participant()->create_topic(rd::topics::kSensorBundle.name, type.get_type_name(),
                                                        fdds::TOPIC_QOS_DEFAULT);
  ASSERT_NE(topic, nullptr);
  fdds::Publisher* publisher = evil.participant()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos qos;
  ASSERT_EQ(publisher->get_datawriter_qos_from_profile("rimp_state_lockstep_writer", qos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  fdds::DataWriter* writer = publisher->create_datawriter(topic, qos);
  ASSERT_NE(writer, nullptr);
  ASSERT_TRUE(spinUntil(evil, [&] { return rd::Node::matchedReaders(writer) >= 2; }));
  msg::SensorBundle s;
  for (std::uint64_t k = 1; k <= 5; ++k) {
    s.header().seq(k);
    ASSERT_TRUE(writer->write(&s));
  }
  // Reliable: acknowledged means in both readers' histories, to be taken on their next wake-up.
  ASSERT_EQ(writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  const auto beats = [&](const std::string& node) { return status.latest[node].heartbeat(); };
  const auto symbolic_beat = beats("rimp-symbolic"), reactive_beat = beats("rimp-reactive");
  ASSERT_TRUE(spinUntil(peer, [&] {
    return beats("rimp-symbolic") > symbolic_beat + 2 && beats("rimp-reactive") > reactive_beat + 2;
  })) << "a receiver stopped its heartbeat";
  EXPECT_TRUE(symbolic.running());
  EXPECT_TRUE(reactive.running());
  publisher->delete_datawriter(writer);
  evil.participant()->delete_publisher(publisher);
  symbolic.signal(SIGTERM);
  reactive.signal(SIGTERM);
  EXPECT_EQ(symbolic.waitExit(10s).value_or(-1), 0);
  EXPECT_EQ(reactive.waitExit(10s).value_or(-1), 0);
}
#endif
