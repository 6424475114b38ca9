// `rimp record`: what is published on the domain ends up in the MCAP file, with the header's
// sim-time stamp as log_time, and SIGTERM finalizes the file. By default each message is the
// CDR that was on the wire (omgidl schemas, decoded by Foxglove's reader and compared with
// `rimp echo`); with --json, the JSON of rimp::dds::toJson.
#include "rimp/dds/node.hpp"  // before process_util.hpp, which may not include it
#include "process_util.hpp"
#include "rimp/dds/raw.hpp"
#include "rimp/mcap/mcap.hpp"
#include "rimp/msg/idl_text.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using rimp::test::Child;

namespace {
constexpr int kDomain = 71;

// Own copies (not process_util's) so this test only needs its Child.
std::vector<std::string> recorderEnv() {
  return {"RIMP_DOMAIN_ID=" + std::to_string(kDomain), "RIMP_DDS_PROFILE=loopback",
          "RIMP_DDS_DIR=" RIMP_SOURCE_DIR "/deploy/dds", "RIMP_CLOCK_MODE=lockstep"};
}
rimp::dds::DdsSettings testSettings() {
  rimp::dds::DdsSettings s;
  s.domain_id = kDomain;
  s.profile = "loopback";
  s.profile_dir = RIMP_SOURCE_DIR "/deploy/dds";
  s.lockstep = true;
  return s;
}

std::uint64_t wallNs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}
// What a recorder made of one session: the published SimClocks (headers filled), the file.
struct Recorded {
  std::vector<rimp::msg::SimClock> clocks;
  std::uint64_t wall_before{0};
  rimp::mcap::File file;
  std::map<std::string, std::uint16_t> channel;
};

// Runs `rimp record` (plus `rimp echo sim/clock` into `echo_out` when given) while the test
// publishes one SymbolicAction before the recorder starts and five SimClocks after.
void recordSession(const fs::path& out, const std::vector<std::string>& extra, const fs::path& echo_out,
                   Recorded& rec) {
  fs::remove(out);
  rimp::dds::Node node("test-record", testSettings());
  // A command (transient-local) published before the recorder starts: a late joiner gets it.
  auto actions = node.createWriter(rimp::dds::topics::kAction);
  rimp::msg::SymbolicAction action;
  action.action_id(7);
  action.kind(rimp::msg::ACTION_GRASP_OBJECT);
  action.object_id(1);
  node.setSimTime(0.5);
  ASSERT_TRUE(actions->publish(action));
  auto clock = node.createWriter(rimp::dds::topics::kClock);

  rec.wall_before = wallNs();
  std::vector<std::string> args{"record", "--out", out.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  Child recorder(RIMP_CLI_EXE, args, recorderEnv());
  ASSERT_TRUE(recorder.started());
  std::unique_ptr<Child> echo;
  int readers = 1;
  if (!echo_out.empty()) {
    echo = std::make_unique<Child>(RIMP_CLI_EXE, std::vector<std::string>{"echo", "sim/clock", "--count", "5"},
                                   recorderEnv(), echo_out.string());
    ASSERT_TRUE(echo->started());
    readers = 2;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (rimp::dds::Node::matchedReaders(clock->raw()) < readers && std::chrono::steady_clock::now() < deadline) {
    node.spinOnce(std::chrono::milliseconds(50));
  }
  ASSERT_GE(rimp::dds::Node::matchedReaders(clock->raw()), readers) << "the recorder (or echo) never subscribed";
  node.spinOnce(std::chrono::milliseconds(300));
  for (int k = 0; k < 5; ++k) {
    rimp::msg::SimClock c;
    c.step(30 + k);
    c.time(1.5 + 0.05 * k);
    c.dt(0.05);
    node.setSimTime(1.5 + 0.05 * k);
    ASSERT_TRUE(clock->publish(c));
    rec.clocks.push_back(c);
    node.spinOnce(std::chrono::milliseconds(20));
  }
  node.spinOnce(std::chrono::milliseconds(500));
  if (echo) {
    const auto echo_code = echo->waitExit(std::chrono::seconds(15));
    ASSERT_TRUE(echo_code.has_value()) << "rimp echo did not get its 5 messages";
    EXPECT_EQ(*echo_code, 0);
  }
  recorder.signal(SIGTERM);
  const auto code = recorder.waitExit(std::chrono::seconds(15));
  ASSERT_TRUE(code.has_value()) << "the recorder did not stop on SIGTERM";
  EXPECT_EQ(*code, 0);
  rec.file = rimp::mcap::readFile(out.string());  // throws if not finalized
  EXPECT_FALSE(rec.file.truncated);
  for (const auto& [id, ch] : rec.file.channels) rec.channel[ch.topic] = id;
  EXPECT_EQ(rec.channel.size(), 17U);  // every topic of the contract
}

// tools/mcap-check (Foxglove's @mcap/core and omgidl-serialization) on the file; its --json
// report, or null after a failure (reported).
nlohmann::json mcapCheck(const fs::path& out, const std::string& extra) {
  const std::string node_exe = RIMP_NODE;
  if (node_exe.empty()) {
    ADD_FAILURE() << "node was not found when this build was configured: run deploy/setup.sh, then configure again";
    return nullptr;
  }
  const fs::path report = out.string() + ".check.json";
  const std::string cmd = node_exe + " " RIMP_MCAP_CHECK " --json " + extra + " " + out.string() + " >" +
                          report.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(report);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(report);
  const bool passed = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  EXPECT_TRUE(passed) << cmd << "\n" << text;
  return passed ? nlohmann::json::parse(text) : nlohmann::json(nullptr);
}
}  // namespace

TEST(RecordProcess, RecordsTheWireBytesWithOmgidlSchemas) {
  const fs::path out = fs::temp_directory_path() / ("rimp_test_record_cdr_" + std::to_string(::getpid()) + ".mcap");
  const fs::path echo = out.string() + ".echo.jsonl";
  Recorded rec;
  recordSession(out, {}, echo, rec);
  if (HasFatalFailure()) return;
  const auto& file = rec.file;
  for (const auto& [id, ch] : file.channels) {
    EXPECT_EQ(ch.message_encoding, "cdr") << ch.topic;
    ASSERT_EQ(file.schemas.count(ch.schema_id), 1U) << ch.topic;
    const auto& schema = file.schemas.at(ch.schema_id);
    EXPECT_EQ(schema.encoding, "omgidl") << ch.topic;
    ASSERT_EQ(schema.name.rfind("rimp::msg::", 0), 0U) << schema.name;
    // The embedded IDL, standing alone: no preprocessor line, the root struct in it.
    const char* idl = rimp::msg::idlText(schema.name.substr(11));
    ASSERT_NE(idl, nullptr) << schema.name;
    EXPECT_EQ(schema.data, idl);
    EXPECT_EQ(schema.data.find("#include"), std::string::npos) << schema.name;
    EXPECT_NE(schema.data.find("struct " + schema.name.substr(11) + " {"), std::string::npos) << schema.name;
  }
  EXPECT_NE(file.schemas.at(file.channels.at(rec.channel.at("rt/rimp/sim/clock")).schema_id).data.find("struct Header {"),
            std::string::npos)
      << "the included Common.idl is missing";
  std::vector<const rimp::mcap::Message*> clocks, actions;
  for (const auto& m : file.messages) {
    if (m.channel_id == rec.channel.at("rt/rimp/sim/clock")) clocks.push_back(&m);
    if (m.channel_id == rec.channel.at("rt/rimp/task/action")) actions.push_back(&m);
  }
  ASSERT_EQ(clocks.size(), 5U);
  for (std::size_t k = 0; k < clocks.size(); ++k) {
    // Byte for byte what a SimClock writer puts on the wire.
    auto sent = rec.clocks[k];
    const auto wire = rimp::dds::encodeRaw(sent);
    EXPECT_EQ(clocks[k]->data, std::string(wire.bytes.begin(), wire.bytes.end())) << "clock " << k;
    EXPECT_EQ(clocks[k]->log_time, static_cast<std::uint64_t>(std::llround(sent.header().stamp() * 1e9)));
    EXPECT_EQ(clocks[k]->sequence, sent.header().seq());
    EXPECT_GE(clocks[k]->publish_time, rec.wall_before);
    EXPECT_LE(clocks[k]->publish_time, wallNs());
  }
  ASSERT_EQ(actions.size(), 1U);
  rimp::msg::SymbolicAction action;
  ASSERT_TRUE(rimp::dds::decodeRaw(reinterpret_cast<const unsigned char*>(actions[0]->data.data()),
                                   actions[0]->data.size(), action));
  EXPECT_EQ(action.action_id(), 7U);
  EXPECT_EQ(actions[0]->log_time, 500'000'000U);

  // Every message decoded by @foxglove/omgidl-serialization; the clocks equal `rimp echo`'s JSON.
  const auto j = mcapCheck(out, "--compare sim/clock=" + echo.string());
  if (!j.is_null()) {
    EXPECT_EQ(j.at("decoded_cdr_messages").get<std::size_t>(), file.messages.size());
    EXPECT_EQ(j.at("compared").at("rt/rimp/sim/clock").get<int>(), 5);
    EXPECT_EQ(j.at("message_encodings"), nlohmann::json::array({"cdr"}));
    EXPECT_EQ(j.at("schema_encodings"), nlohmann::json::array({"omgidl"}));
  }
  fs::remove(echo);
  fs::remove(out);
}

TEST(RecordProcess, JsonFormRecordsEveryTopicWithSimTime) {
  const fs::path out = fs::temp_directory_path() / ("rimp_test_record_" + std::to_string(::getpid()) + ".mcap");
  Recorded rec;
  recordSession(out, {"--json"}, {}, rec);
  if (HasFatalFailure()) return;
  const auto& file = rec.file;
  const auto& channel = rec.channel;
  const std::uint64_t wall_before = rec.wall_before;
  for (const auto& [id, ch] : file.channels) {
    EXPECT_EQ(ch.message_encoding, "json");
    ASSERT_EQ(file.schemas.count(ch.schema_id), 1U) << ch.topic;
    EXPECT_EQ(file.schemas.at(ch.schema_id).encoding, "jsonschema");
  }
  ASSERT_EQ(channel.count("rt/rimp/sim/clock"), 1U);
  std::vector<const rimp::mcap::Message*> clocks, recorded_actions;
  for (const auto& m : file.messages) {
    if (m.channel_id == channel.at("rt/rimp/sim/clock")) clocks.push_back(&m);
    if (m.channel_id == channel.at("rt/rimp/task/action")) recorded_actions.push_back(&m);
  }
  ASSERT_EQ(clocks.size(), 5U);
  for (std::size_t k = 0; k < clocks.size(); ++k) {
    const auto j = nlohmann::json::parse(clocks[k]->data);
    const double stamp = j.at("header").at("stamp").get<double>();
    EXPECT_EQ(clocks[k]->log_time, static_cast<std::uint64_t>(std::llround(stamp * 1e9)));
    EXPECT_NEAR(stamp, 1.5 + 0.05 * static_cast<double>(k), 1e-12);
    EXPECT_EQ(j.at("step").get<int>(), 30 + static_cast<int>(k));
    EXPECT_GE(clocks[k]->publish_time, wall_before);
    EXPECT_LE(clocks[k]->publish_time, wallNs());
  }
  ASSERT_EQ(recorded_actions.size(), 1U);
  EXPECT_EQ(nlohmann::json::parse(recorded_actions[0]->data).at("action_id").get<int>(), 7);
  EXPECT_EQ(recorded_actions[0]->log_time, 500'000'000U);

  // The same file through Foxglove's @mcap/core: the same channels and messages, every CRC holds.
  const auto j = mcapCheck(out, "");
  if (!j.is_null()) {
    EXPECT_EQ(j.at("channels").get<std::size_t>(), file.channels.size());
    EXPECT_EQ(j.at("messages").get<std::size_t>(), file.messages.size());
    EXPECT_EQ(j.at("indexed_messages").get<std::size_t>(), file.messages.size());
    EXPECT_EQ(j.at("library").get<std::string>(), "rimp record");
  }
  fs::remove(out);
}
