// rimp-reactive --timing FILE (services/reactive/app/timing.hpp) after a respawn: the new
// incarnation keeps what the earlier one wrote there, and the figures at the top are over both.
// Counts only: no durations are asserted.
#include "timing.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace {

using rimp::reactive_app::StepTiming;

nlohmann::json read(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string tempPath() {
  return (std::filesystem::temp_directory_path() / ("rimp_timing_" + std::to_string(::getpid()) + ".json")).string();
}

void steps(StepTiming& t, std::uint64_t from, int n, bool held) {
  for (int k = 0; k < n; ++k) {
    t.arrived(from + k);
    t.stepDone(from + k, held);
  }
}

TEST(ReactiveTiming, ARespawnedIncarnationKeepsTheFiguresOfTheEarlierOne) {
  const std::string path = tempPath();
  std::remove(path.c_str());
  {
    StepTiming first;
    EXPECT_EQ(first.keepEarlier(path, 0x11), "") << "no file yet: the first incarnation";
    steps(first, 1, 5, false);
    ASSERT_TRUE(first.write(path));
    steps(first, 6, 2, true);  // written again (now and then, and at exit): replaces its own entry
    ASSERT_TRUE(first.write(path));
  }
  StepTiming second;
  EXPECT_EQ(second.keepEarlier(path, 0x22), "");
  steps(second, 7, 3, false);
  ASSERT_TRUE(second.write(path));
  const auto j = read(path);
  ASSERT_EQ(j.at("incarnations").size(), 2u);
  EXPECT_EQ(j["incarnations"][0]["incarnation"], "0000000000000011");
  EXPECT_EQ(j["incarnations"][0]["control_step"]["steps"], 7);
  EXPECT_EQ(j["incarnations"][0]["control_step"]["held_steps"], 2);
  EXPECT_EQ(j["incarnations"][1]["incarnation"], "0000000000000022");
  EXPECT_EQ(j["incarnations"][1]["control_step"]["steps"], 3);
  EXPECT_EQ(j["control_step"]["steps"], 10) << "over both incarnations";
  EXPECT_EQ(j["control_step"]["held_steps"], 2);
  EXPECT_GE(j["control_step"]["max_ms"].get<double>(), j["control_step"]["p99_ms"].get<double>());

  // A third incarnation keeps both.
  StepTiming third;
  EXPECT_EQ(third.keepEarlier(path, 0x33), "");
  ASSERT_TRUE(third.write(path));
  EXPECT_EQ(read(path).at("incarnations").size(), 3u);
  EXPECT_EQ(read(path)["control_step"]["steps"], 10);
  std::remove(path.c_str());
}

TEST(ReactiveTiming, AnUnreadableFileIsReportedAndReplaced) {
  const std::string path = tempPath();
  std::ofstream(path) << "{\"control_step\": ";  // cut short
  StepTiming t;
  EXPECT_NE(t.keepEarlier(path, 0x44), "");
  steps(t, 1, 2, false);
  ASSERT_TRUE(t.write(path));
  const auto j = read(path);
  EXPECT_EQ(j.at("incarnations").size(), 1u);
  EXPECT_EQ(j["control_step"]["steps"], 2);
  std::remove(path.c_str());
}

}  // namespace
