// Closed loop, in one process: simulator + action executor + informative planner.
#include "harness.hpp"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <cstdlib>

namespace {

rimp::scenario::ScenarioWithTruth load(const std::string& name) {
  return rimp::scenario::loadScenarioWithTruth(RIMP_SOURCE_DIR "/deploy/scenarios/" + name + ".yaml");
}

rimp::reactive::Action grasp(std::uint64_t id, int object) {
  rimp::reactive::Action a;
  a.id = id;
  a.kind = rimp::reactive::ActionKind::Grasp;
  a.object = object;
  return a;
}

rimp::reactive::Action release(std::uint64_t id, int object, const rimp::scenario::Knowledge& k,
                               const std::string& region) {
  rimp::reactive::Action a;
  a.id = id;
  a.kind = rimp::reactive::ActionKind::Release;
  a.object = object;
  a.region = region;
  a.target = k.region(region)->centroid();
  return a;
}

}  // namespace

// RIMP_LOG=debug (or trace) shows the executor's decisions.
class LogLevelFromEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    if (const char* level = std::getenv("RIMP_LOG")) spdlog::set_level(spdlog::level::from_str(level));
  }
};
const auto* const kLogEnvironment = ::testing::AddGlobalTestEnvironment(new LogLevelFromEnvironment);

TEST(ClosedLoop, SingleObjectIsGraspedAndReleasedInItsRegionWithoutCollision) {
  const auto s = load("single_object");
  rimp::test::SystemHarness h(s);
  const auto g = h.run(grasp(1, 1), 400.0);
  ASSERT_TRUE(g.has_value()) << "grasp did not end; phase: " << h.executor().status().phase;
  ASSERT_TRUE(g->succeeded) << g->message;
  EXPECT_EQ(h.sim().robotState().held_object, 1);
  const auto* b = h.executor().belief(1);
  ASSERT_NE(b, nullptr);
  const auto r = h.run(release(2, 1, s.knowledge, "r1"), 400.0);
  ASSERT_TRUE(r.has_value()) << "release did not end; phase: " << h.executor().status().phase;
  ASSERT_TRUE(r->succeeded) << r->message;
  EXPECT_TRUE(rimp::geometry::contains(s.knowledge.region("r1")->polygon, h.sim().objectTruePosition(1)));
  EXPECT_EQ(h.sim().collisionCount(), 0u);
}

