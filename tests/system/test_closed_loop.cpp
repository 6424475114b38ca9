// Closed loop, in one process: simulator + action executor + informative planner, on the
// scenarios shipped in deploy/scenarios (each file's header says what it shows).
#include "harness.hpp"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>

namespace {

using rimp::reactive::Action;
using rimp::reactive::ActionKind;
using rimp::reactive::FailureReason;
using rimp::reactive::PlanReason;

rimp::scenario::ScenarioWithTruth load(const std::string& name) {
  return rimp::scenario::loadScenarioWithTruth(RIMP_SOURCE_DIR "/deploy/scenarios/" + name + ".yaml");
}

Action grasp(std::uint64_t id, int object) {
  Action a;
  a.id = id;
  a.kind = ActionKind::Grasp;
  a.object = object;
  return a;
}

Action release(std::uint64_t id, int object, const rimp::scenario::Knowledge& k, const std::string& region) {
  Action a;
  a.id = id;
  a.kind = ActionKind::Release;
  a.object = object;
  a.region = region;
  a.target = k.region(region)->centroid();
  return a;
}

// What one action did: its outcome, the sim time it took and the executor's status at its end.
struct ActionRun {
  std::optional<rimp::reactive::ActionOutcome> outcome;
  double sim_time{0.0};
  rimp::reactive::ExecutorStatus status;
  bool ok() const { return outcome && outcome->succeeded; }
  std::string why() const { return outcome ? outcome->message : "did not end; phase " + status.phase; }
};

ActionRun runAction(rimp::test::SystemHarness& h, const Action& a, double max_time) {
  ActionRun r;
  const double t0 = h.sim().robotState().time;
  r.outcome = h.run(a, max_time);
  r.sim_time = h.sim().robotState().time - t0;
  r.status = h.executor().status();
  std::cout << "  action " << a.id << (a.kind == ActionKind::Grasp ? " grasp " : " release ") << a.object
            << (a.region.empty() ? "" : " -> " + a.region) << ": "
            << (r.ok() ? "ok" : "FAILED (" + r.why() + ")") << ", sim time " << r.sim_time << " s, replans "
            << r.status.replans << " [";
  for (auto reason : r.status.replan_reasons) std::cout << " " << rimp::reactive::toString(reason) << ";";
  std::cout << " ], fix episodes " << r.status.fix_episodes << ", collisions so far " << h.sim().collisionCount()
            << "\n";
  return r;
}

bool contains(const std::vector<PlanReason>& reasons, PlanReason r) {
  return std::find(reasons.begin(), reasons.end(), r) != reasons.end();
}

bool inRegion(rimp::test::SystemHarness& h, const rimp::scenario::Knowledge& k, int object, const std::string& region) {
  return rimp::geometry::contains(k.region(region)->polygon, h.sim().objectTruePosition(object));
}

// GraspObject(1) then ReleaseObject(1, r1); returns the grasp's run (the replans happen there).
// Sensor-noise seed of the simulator for the running test (the tests run on several).
std::uint64_t g_seed = 1;
std::uint64_t seed() { return g_seed; }

ActionRun graspAndReleaseInR1(const std::string& scenario) {
  const auto s = load(scenario);
  rimp::test::SystemHarness h(s, seed());
  const ActionRun g = runAction(h, grasp(1, 1), 400.0);
  EXPECT_TRUE(g.ok()) << g.why();
  if (!g.ok()) return g;
  EXPECT_EQ(h.sim().robotState().held_object, 1);
  const ActionRun r = runAction(h, release(2, 1, s.knowledge, "r1"), 400.0);
  EXPECT_TRUE(r.ok()) << r.why();
  EXPECT_TRUE(inRegion(h, s.knowledge, 1, "r1")) << "object 1 at " << h.sim().objectTruePosition(1).transpose();
  EXPECT_EQ(h.sim().collisionCount(), 0u);
  return g;
}

}  // namespace

// RIMP_LOG=debug (or trace) shows the executor's decisions.
class LogLevelFromEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    if (const char* level = std::getenv("RIMP_LOG")) spdlog::set_level(spdlog::level::from_str(level));
  }
};
const auto* const kLogEnvironment = ::testing::AddGlobalTestEnvironment(new LogLevelFromEnvironment);

// Every scenario runs with several sensor-noise seeds: the outcome must not hang on one draw.
class ClosedLoop : public ::testing::TestWithParam<std::uint64_t> {
 protected:
  void SetUp() override { g_seed = GetParam(); }
};
INSTANTIATE_TEST_SUITE_P(Seeds, ClosedLoop, ::testing::Values(1u, 2u, 3u),
                         [](const auto& info) { return "seed" + std::to_string(info.param); });

TEST_P(ClosedLoop, SingleObjectIsGraspedAndReleasedInItsRegionWithoutCollision) {
  graspAndReleaseInR1("single_object");
}

// Section VI-B (i): the slab hides the object from the planned viewpoints.
TEST_P(ClosedLoop, ReplanHiddenReplansForUncertaintyOnlyAndSucceeds) {
  const ActionRun g = graspAndReleaseInR1("replan_hidden");
  EXPECT_TRUE(contains(g.status.replan_reasons, PlanReason::Uncertainty));
  EXPECT_FALSE(contains(g.status.replan_reasons, PlanReason::MeanDeviation));
  EXPECT_FALSE(contains(g.status.replan_reasons, PlanReason::WaypointInObstacle));
}

// Section VI-B (ii): the prior mean is 1.2 m off.
TEST_P(ClosedLoop, ReplanMeanReplansForMeanDeviationAndSucceeds) {
  const ActionRun g = graspAndReleaseInR1("replan_mean");
  EXPECT_TRUE(contains(g.status.replan_reasons, PlanReason::MeanDeviation));
  EXPECT_FALSE(contains(g.status.replan_reasons, PlanReason::WaypointInObstacle));
}

// Section VI-B (ii) alone: the truth lies between the start and the prior mean, so the object is
// seen before any planned viewpoint and only the mean deviates from the plan.
TEST_P(ClosedLoop, ReplanMeanReplansForMeanDeviationOnly) {
  const ActionRun g = graspAndReleaseInR1("replan_mean");
  EXPECT_TRUE(contains(g.status.replan_reasons, PlanReason::MeanDeviation));
  EXPECT_FALSE(contains(g.status.replan_reasons, PlanReason::Uncertainty));
  EXPECT_FALSE(contains(g.status.replan_reasons, PlanReason::WaypointInObstacle));
}

// Section VI-B (iii): the octagon covers the planned corridor.
TEST_P(ClosedLoop, ReplanWaypointReplansForAWaypointInAnObstacleOnlyAndSucceeds) {
  const ActionRun g = graspAndReleaseInR1("replan_waypoint");
  EXPECT_TRUE(contains(g.status.replan_reasons, PlanReason::WaypointInObstacle));
  EXPECT_FALSE(contains(g.status.replan_reasons, PlanReason::Uncertainty));
  EXPECT_FALSE(contains(g.status.replan_reasons, PlanReason::MeanDeviation));
}

// Section VI-C: the same extreme prior fails with a 1.5 m range...
TEST_P(ClosedLoop, FailureSmallRangeCannotGraspTheObject) {
  const auto s = load("failure_small_range");
  rimp::test::SystemHarness h(s, seed());
  const ActionRun g = runAction(h, grasp(1, 1), 400.0);
  ASSERT_TRUE(g.outcome.has_value()) << g.why();
  EXPECT_FALSE(g.outcome->succeeded);
  EXPECT_TRUE(g.outcome->reason == FailureReason::CannotLocalize || g.outcome->reason == FailureReason::NoPlan)
      << rimp::reactive::toString(g.outcome->reason) << ": " << g.outcome->message;
  EXPECT_EQ(h.sim().robotState().held_object, 0);
  EXPECT_EQ(h.sim().collisionCount(), 0u);
}

// ...and succeeds with 4 m.
TEST_P(ClosedLoop, FailureLargeRangeGraspsAndReleasesTheObject) {
  graspAndReleaseInR1("failure_large_range");
}

// Section VI-A: clockwise rotation; every release target is occupied by another object.
TEST_P(ClosedLoop, RotationCompletesAllThreePairsWithFixModeAndNoCollision) {
  const auto s = load("rotation");
  rimp::test::SystemHarness h(s, seed());
  int fix_episodes = 0;
  const std::vector<std::pair<int, std::string>> pairs{{1, "r2"}, {2, "r3"}, {3, "r1"}};
  std::uint64_t id = 1;
  for (const auto& [object, region] : pairs) {
    const ActionRun g = runAction(h, grasp(id++, object), 600.0);
    ASSERT_TRUE(g.ok()) << "grasp " << object << ": " << g.why();
    const ActionRun r = runAction(h, release(id++, object, s.knowledge, region), 900.0);
    ASSERT_TRUE(r.ok()) << "release " << object << " in " << region << ": " << r.why();
    EXPECT_TRUE(inRegion(h, s.knowledge, object, region))
        << "object " << object << " at " << h.sim().objectTruePosition(object).transpose();
    fix_episodes += r.status.fix_episodes;
  }
  EXPECT_GE(fix_episodes, 1);
  EXPECT_EQ(h.sim().collisionCount(), 0u);
}
