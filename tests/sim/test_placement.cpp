// The summary's placement check: an object must end in the region of the task's last release.
#include "rimp/sim/placement.hpp"

#include <gtest/gtest.h>

namespace {

using rimp::geometry::Vec2;

rimp::scenario::Knowledge twoRegions() {
  rimp::scenario::Knowledge k;
  k.regions.push_back({"r1", {{0, 0}, {1, 0}, {1, 1}, {0, 1}}});
  k.regions.push_back({"r2", {{4, 0}, {5, 0}, {5, 1}, {4, 1}}});
  return k;
}

TEST(Placement, TheLastSuccessfulReleaseCounts) {
  rimp::sim::PlacementLog log;
  log.onAction(1, false, 1, "");     // GraspObject(1)
  log.onAction(2, true, 1, "r1");    // ReleaseObject(1, r1)
  log.onAction(3, true, 1, "r2");    // ReleaseObject(1, r2): fails, so r1 stands
  log.onResult(1, true, 1.0);
  log.onResult(2, true, 2.0);
  log.onResult(3, false, 3.0);
  const auto k = twoRegions();
  auto at = [](Vec2 p) { return [p](int) { return p; }; };
  auto j = log.check(k, at({0.5, 0.5}));
  EXPECT_EQ(j["checked"], 1);
  EXPECT_EQ(j["mismatches"], 0);
  EXPECT_EQ(j["objects"][0]["region"], "r1");
  // Moved away afterwards (e.g. by Fix mode, which is no task action): a mismatch, with how far.
  j = log.check(k, at({1.5, 0.5}));
  EXPECT_EQ(j["mismatches"], 1);
  EXPECT_FALSE(j["objects"][0]["inside"].get<bool>());
  EXPECT_NEAR(j["objects"][0]["distance_outside"].get<double>(), 0.5, 1e-9);
  ASSERT_EQ(log.releases().size(), 1u);
  EXPECT_DOUBLE_EQ(log.releases()[0].time, 2.0);
}

TEST(Placement, ALaterReleaseElsewhereReplacesTheEarlierOne) {
  rimp::sim::PlacementLog log;
  log.onAction(2, true, 1, "r1");
  log.onResult(2, true, 2.0);
  log.onAction(4, true, 1, "r2");
  log.onResult(4, true, 4.0);
  log.onResult(4, true, 5.0);  // a transient-local repeat is not a second release
  const auto k = twoRegions();
  EXPECT_EQ(log.check(k, [](int) { return Vec2(0.5, 0.5); })["mismatches"], 1);
  EXPECT_EQ(log.check(k, [](int) { return Vec2(4.5, 0.5); })["mismatches"], 0);
  EXPECT_EQ(log.releases().size(), 2u);
}

TEST(Placement, AnObjectGraspedAgainIsNotClaimedPlaced) {
  rimp::sim::PlacementLog log;
  log.onAction(1, false, 1, "");
  log.onAction(2, true, 1, "r1");
  log.onAction(3, false, 1, "");  // a patrol takes it again
  log.onResult(1, true, 1.0);
  log.onResult(2, true, 2.0);
  log.onResult(3, true, 3.0);
  auto j = log.check(twoRegions(), [](int) { return Vec2(3, 3); });
  EXPECT_EQ(j["checked"], 0);
  EXPECT_EQ(j["mismatches"], 0);
  EXPECT_TRUE(j["objects"][0]["held"].get<bool>());
  log.onAction(4, true, 1, "r2");
  log.onResult(4, true, 4.0);
  j = log.check(twoRegions(), [](int) { return Vec2(3, 3); });
  EXPECT_EQ(j["checked"], 1);
  EXPECT_EQ(j["mismatches"], 1);
}

TEST(Placement, ObjectsNeverReleasedAreNotChecked) {
  rimp::sim::PlacementLog log;
  log.onAction(1, false, 3, "");
  log.onResult(1, true, 1.0);
  log.onResult(9, true, 1.0);  // a result for an action never seen
  const auto j = log.check(twoRegions(), [](int) { return Vec2(9, 9); });
  EXPECT_EQ(j["checked"], 0);
  EXPECT_EQ(j["mismatches"], 0);
}

}  // namespace

namespace {

// rimp-sim --resume (issue 11): the log goes into the checkpoint, so a resumed simulator judges
// the releases made before its restart, and a result replayed to it (transient-local) after the
// restart is not a second release.
TEST(Placement, ALogThroughTheCheckpointJudgesTheReleasesBeforeTheRestart) {
  rimp::sim::PlacementLog log;
  log.onAction(1, false, 1, "");
  log.onAction(2, true, 1, "r1");
  log.onAction(3, true, 2, "r2");  // sent, no result yet
  log.onAction(5, false, 2, "");
  log.onResult(1, true, 1.0);
  log.onResult(2, true, 2.0);
  log.onResult(5, true, 2.5);  // object 2 in the gripper
  const auto restored =
      rimp::sim::PlacementLog::fromJson(nlohmann::json::parse(log.toJson().dump()));  // through the file's text
  const auto k = twoRegions();
  auto truth = [](int id) { return id == 1 ? Vec2(0.5, 0.5) : Vec2(4.5, 0.5); };
  EXPECT_EQ(restored.check(k, truth), log.check(k, truth));
  EXPECT_EQ(restored.check(k, truth)["checked"], 1);
  auto resumed = restored;
  resumed.onResult(2, true, 9.0);  // the replay of a result it already had
  resumed.onResult(3, true, 9.5);  // the result of the release sent before the restart
  ASSERT_EQ(resumed.releases().size(), 2u);
  EXPECT_DOUBLE_EQ(resumed.releases()[0].time, 2.0);
  EXPECT_EQ(resumed.releases()[1].region, "r2");
  EXPECT_EQ(resumed.check(k, truth)["checked"], 2);
  EXPECT_EQ(resumed.check(k, truth)["mismatches"], 0);
  EXPECT_EQ(resumed.check(k, [](int) { return Vec2(2.5, 0.5); })["mismatches"], 2);
}

TEST(Placement, AMalformedLogIsRefusedWithWhatIsWrong) {
  nlohmann::json j = rimp::sim::PlacementLog().toJson();
  j.erase("releases");
  try {
    rimp::sim::PlacementLog::fromJson(j);
    FAIL() << "accepted a log without releases";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("releases"), std::string::npos) << e.what();
  }
}

}  // namespace
