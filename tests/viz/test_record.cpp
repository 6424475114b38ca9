// `rimp record`: what is published on the domain ends up in the MCAP file, with the header's
// sim-time stamp as log_time, and SIGTERM finalizes the file.
#include "rimp/dds/node.hpp"  // before process_util.hpp, which may not include it
#include "process_util.hpp"
#include "rimp/mcap/mcap.hpp"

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
}  // namespace

TEST(RecordProcess, RecordsEveryTopicWithSimTimeAndFinalizesOnSigterm) {
  const fs::path out = fs::temp_directory_path() / ("rimp_test_record_" + std::to_string(::getpid()) + ".mcap");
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

  const std::uint64_t wall_before = wallNs();
  Child recorder(RIMP_CLI_EXE, {"record", "--out", out.string()}, recorderEnv());
  ASSERT_TRUE(recorder.started());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (rimp::dds::Node::matchedReaders(clock->raw()) < 1 && std::chrono::steady_clock::now() < deadline) {
    node.spinOnce(std::chrono::milliseconds(50));
  }
  ASSERT_GE(rimp::dds::Node::matchedReaders(clock->raw()), 1) << "the recorder never subscribed";
  node.spinOnce(std::chrono::milliseconds(300));
  for (int k = 0; k < 5; ++k) {
    rimp::msg::SimClock c;
    c.step(30 + k);
    c.time(1.5 + 0.05 * k);
    c.dt(0.05);
    node.setSimTime(1.5 + 0.05 * k);
    ASSERT_TRUE(clock->publish(c));
    node.spinOnce(std::chrono::milliseconds(20));
  }
  node.spinOnce(std::chrono::milliseconds(500));
  recorder.signal(SIGTERM);
  const auto code = recorder.waitExit(std::chrono::seconds(15));
  ASSERT_TRUE(code.has_value()) << "the recorder did not stop on SIGTERM";
  EXPECT_EQ(*code, 0);

  const rimp::mcap::File file = rimp::mcap::readFile(out.string());  // throws if not finalized
  EXPECT_FALSE(file.truncated);
  std::map<std::string, std::uint16_t> channel;
  for (const auto& [id, ch] : file.channels) {
    channel[ch.topic] = id;
    EXPECT_EQ(ch.message_encoding, "json");
    ASSERT_EQ(file.schemas.count(ch.schema_id), 1U) << ch.topic;
    EXPECT_EQ(file.schemas.at(ch.schema_id).encoding, "jsonschema");
  }
  EXPECT_EQ(channel.size(), 16U);  // every topic of the contract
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

  // The same file through Foxglove's @mcap/core (tools/mcap-check, installed by deploy/setup.sh):
  // an independent reader sees the same channels and messages, and every CRC holds.
  const std::string node_exe = RIMP_NODE;
  if (node_exe.empty()) {
    ADD_FAILURE() << "node was not found when this build was configured: run deploy/setup.sh, then configure again";
  } else {
    const fs::path report = out.string() + ".check.json";
    const std::string cmd = node_exe + " " RIMP_MCAP_CHECK " --json " + out.string() + " >" + report.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    std::ifstream in(report);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    fs::remove(report);
    const bool passed = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    EXPECT_TRUE(passed) << cmd << "\n" << text;
    if (passed) {  // (not ASSERT: the recording below is still removed)
      const auto j = nlohmann::json::parse(text);
      EXPECT_EQ(j.at("channels").get<std::size_t>(), file.channels.size());
      EXPECT_EQ(j.at("messages").get<std::size_t>(), file.messages.size());
      EXPECT_EQ(j.at("indexed_messages").get<std::size_t>(), file.messages.size());
      EXPECT_EQ(j.at("library").get<std::string>(), "rimp record");
    }
  }
  fs::remove(out);
}
