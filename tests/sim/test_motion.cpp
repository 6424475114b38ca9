// Unicycle stepping, command limits, collisions and clearance of the Simulator.
#include "rimp/sim/simulator.hpp"
#include "rimp/sim/unicycle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "sim_fixtures.hpp"

namespace rimp::sim {
namespace {

using geometry::Pose2;
using geometry::Vec2;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(SimulatorMotion, ConstantCommandFollowsTheClosedFormArc) {
  Simulator sim(test::room(10.0, 10.0, {3.0, 3.0}, 0.2), 1);
  sim.setCommand(0.3, 0.6);
  for (int i = 0; i < 60; ++i) sim.step();
  const RobotState s = sim.robotState();
  const double t = 60 * 0.05;
  const double x = 3.0 + 0.3 / 0.6 * (std::sin(0.2 + 0.6 * t) - std::sin(0.2));
  const double y = 3.0 - 0.3 / 0.6 * (std::cos(0.2 + 0.6 * t) - std::cos(0.2));
  EXPECT_NEAR(s.pose.position.x(), x, 1e-11);
  EXPECT_NEAR(s.pose.position.y(), y, 1e-11);
  EXPECT_NEAR(s.pose.psi, 0.2 + 0.6 * t, 1e-11);
  EXPECT_EQ(s.step, 60u);
  EXPECT_NEAR(s.time, t, 1e-12);
  EXPECT_DOUBLE_EQ(s.v, 0.3);
  EXPECT_DOUBLE_EQ(s.omega, 0.6);
  EXPECT_NEAR(sim.summary().path_length, 0.3 * t, 1e-12);
}

TEST(SimulatorMotion, CommandsBeyondTheLimitsAreClampedAndCounted) {
  Simulator sim(test::room(), 1);
  const CommandResult fast = sim.setCommand(2.0, -5.0);
  EXPECT_TRUE(fast.clamped);
  EXPECT_FALSE(fast.refused);
  EXPECT_DOUBLE_EQ(fast.v, 0.4);
  EXPECT_DOUBLE_EQ(fast.omega, -1.0);
  EXPECT_TRUE(contains(fast.reason, "clamped"));
  sim.step();
  EXPECT_DOUBLE_EQ(sim.robotState().v, 0.4);
  EXPECT_DOUBLE_EQ(sim.robotState().omega, -1.0);
  const CommandResult ok = sim.setCommand(0.1, 0.1);
  EXPECT_FALSE(ok.clamped);
  EXPECT_TRUE(ok.reason.empty());
  sim.setCommand(-0.5, 0.0);  // reverse beyond the limit
  EXPECT_EQ(sim.summary().clamped_commands, 2u);
  EXPECT_EQ(sim.summary().commands, 3u);
}

TEST(SimulatorMotion, NonFiniteCommandsAreRefusedZeroAppliedAndCounted) {
  Simulator sim(test::room(), 1);
  sim.setCommand(0.3, 0.0);
  sim.step();
  const Pose2 before = sim.robotState().pose;
  const CommandResult nan = sim.setCommand(std::nan(""), 0.2);
  EXPECT_TRUE(nan.refused);
  EXPECT_EQ(nan.v, 0.0);
  EXPECT_EQ(nan.omega, 0.0);
  EXPECT_TRUE(contains(nan.reason, "non-finite"));
  sim.step();
  EXPECT_EQ(sim.robotState().pose.position, before.position);
  EXPECT_EQ(sim.robotState().pose.psi, before.psi);
  EXPECT_TRUE(sim.setCommand(0.1, INFINITY).refused);
  EXPECT_TRUE(sim.setCommand(-INFINITY, 0.0).refused);
  const Summary summary = sim.summary();
  EXPECT_EQ(summary.refused_commands, 3u);
  EXPECT_EQ(summary.clamped_commands, 0u);
  EXPECT_EQ(sim.summaryJson()["commands"]["refused"], 3);
}

TEST(SimulatorMotion, DrivingIntoAWallStopsAtTheLastFreePoseAndCountsEachCollision) {
  // Robot centre 1 m from the wall x = 0, heading at it: clearance 0.75, 0.02 m per step.
  Simulator sim(test::room(10.0, 10.0, {1.0, 5.0}, M_PI), 1);
  sim.setCommand(0.4, 0.0);
  int first_collision = -1;
  for (int i = 0; i < 100; ++i) {
    const StepReport report = sim.step();
    if (report.collision && first_collision < 0) {
      first_collision = i;
      EXPECT_EQ(report.body, "robot");
      EXPECT_EQ(report.with, "wall");
    }
  }
  // 37 steps leave 0.01 m; the 38th would penetrate 0.01 m and is rejected, as is every later one.
  EXPECT_EQ(first_collision, 37);
  const RobotState state = sim.robotState();
  EXPECT_NEAR(state.pose.position.x(), 1.0 - 37 * 0.02, 1e-9);
  EXPECT_EQ(state.v, 0.0);
  EXPECT_EQ(state.step, 100u);
  const Summary summary = sim.summary();
  EXPECT_EQ(summary.collisions, 63u);
  EXPECT_EQ(sim.collisionCount(), 63u);
  ASSERT_EQ(summary.collision_events.size(), 63u);
  EXPECT_NEAR(summary.collision_events.front().time, 37 * 0.05, 1e-12);
  EXPECT_EQ(summary.collision_events.front().with, "wall");
  EXPECT_NEAR(summary.min_obstacle_clearance, 0.01, 1e-9);
  EXPECT_NEAR(summary.path_length, 37 * 0.02, 1e-12);
  EXPECT_EQ(sim.summaryJson()["collisions"]["count"], 63);
  // Backing away is allowed again.
  sim.setCommand(-0.4, 0.0);
  EXPECT_FALSE(sim.step().collision);
}

TEST(SimulatorMotion, CollisionWithEachObstacleKindIsDetectedAndNamed) {
  struct Case {
    std::string expected;
    std::function<void(scenario::ScenarioWithTruth&)> add;
  };
  const std::vector<Case> cases = {
      {"known polygon 'L'", [](auto& s) { test::addKnown(s, "L", test::lShape()); }},
      {"unknown obstacle 'rock'", [](auto& s) { test::addUnknownDisk(s, "rock", {5.0, 4.5}, 0.4); }},
      {"unknown obstacle 'crate'",
       [](auto& s) { test::addUnknownPolygon(s, "crate", test::square({5.0, 4.5}, 0.4)); }},
      {"recognizable polygon 'shelf'",
       [](auto& s) { test::addRecognizable(s, "shelf", test::square({5.0, 4.5}, 0.4)); }},
      {"object 3", [](auto& s) { test::addObject(s, 3, 0.3, {5.0, 4.5}); }},
  };
  for (const auto& c : cases) {
    auto s = test::room(10.0, 10.0, {2.0, 4.5}, 0.0);
    c.add(s);
    Simulator sim(s, 1);
    sim.setCommand(0.4, 0.0);
    bool collided = false;
    for (int i = 0; i < 400 && !collided; ++i) {
      const StepReport r = sim.step();
      if (r.collision) {
        collided = true;
        EXPECT_EQ(r.with, c.expected);
      }
    }
    EXPECT_TRUE(collided) << c.expected;
    EXPECT_EQ(sim.summary().collisions, 1u) << c.expected;
    EXPECT_GE(sim.summary().min_clearance, -kContactTolerance) << c.expected;
  }
}

TEST(SimulatorMotion, NotchOfANonConvexPolygonIsFreeSpace) {
  // (5.6, 3.6) lies in the convex hull of the L but outside it: 0.6 m from both inner edges.
  auto s = test::room(10.0, 10.0, {5.6, 3.6}, M_PI);
  test::addKnown(s, "L", test::lShape());
  Simulator sim(s, 1);
  EXPECT_NEAR(sim.currentClearance().overall, 0.35, 1e-5);
  EXPECT_NEAR(sim.summary().min_clearance, 0.35, 1e-5);
  EXPECT_EQ(sim.summary().min_clearance_with, "known polygon 'L'");
  // Drive into the inner edge x = 5: 17 free steps, then stopped.
  sim.setCommand(0.4, 0.0);
  int free_steps = 0;
  while (!sim.step().collision) ++free_steps;
  EXPECT_EQ(free_steps, 17);
  EXPECT_NEAR(sim.summary().min_clearance, 0.35 - 17 * 0.02, 1e-5);
}

TEST(SimulatorMotion, MinimumClearanceOverARunIsTheClosestApproach) {
  // Drive past an unknown disk at (5, 5.8), radius 0.3, on the line y = 5: closest approach
  // 0.8 - 0.3 - 0.25 = 0.25 when the robot passes x = 5 (steps land exactly on x = 5).
  auto s = test::room(10.0, 10.0, {2.0, 5.0}, 0.0);
  test::addUnknownDisk(s, "rock", {5.0, 5.8}, 0.3);
  test::addObject(s, 1, 0.2, {8.0, 5.65});  // 0.65 - 0.45 = 0.2 at x = 8, but movable
  Simulator sim(s, 1);
  sim.setCommand(0.4, 0.0);
  for (int i = 0; i < 200; ++i) sim.step();  // to x = 6
  const Summary summary = sim.summary();
  EXPECT_NEAR(summary.min_obstacle_clearance, 0.25, 1e-5);
  EXPECT_EQ(summary.min_obstacle_clearance_with, "unknown obstacle 'rock'");
  EXPECT_NEAR(summary.min_obstacle_clearance_time, 150 * 0.05, 1e-9);
  EXPECT_EQ(summary.collisions, 0u);
  sim.setCommand(0.4, 0.0);
  for (int i = 0; i < 100; ++i) sim.step();  // to x = 8, alongside object 1
  EXPECT_NEAR(sim.summary().min_clearance, 0.2, 1e-5);
  EXPECT_EQ(sim.summary().min_clearance_with, "object 1");
  EXPECT_NEAR(sim.summary().min_obstacle_clearance, 0.25, 1e-5);
}

TEST(SimulatorMotion, InvalidScenarioIsRejectedWithAClearMessage) {
  auto inside = test::room(10.0, 10.0, {4.5, 4.0});
  test::addKnown(inside, "L", test::lShape());
  try {
    Simulator sim(inside, 1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "robot.initial_pose")) << e.what();
    EXPECT_TRUE(contains(e.what(), "known polygon 'L'")) << e.what();
  }
  auto dt = test::room();
  dt.knowledge.sim.dt = 0.0;
  EXPECT_THROW(Simulator(dt, 1), std::invalid_argument);
  auto overlap = test::room();
  test::addObject(overlap, 1, 0.2, {5.0, 5.0});
  test::addUnknownDisk(overlap, "rock", {5.1, 5.0}, 0.3);
  try {
    Simulator sim(overlap, 1);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "object 1")) << e.what();
    EXPECT_TRUE(contains(e.what(), "unknown obstacle 'rock'")) << e.what();
  }
}

TEST(SimulatorMotion, TimeLimitIsReportedNotEnforced) {
  auto s = test::room();
  s.knowledge.sim.time_limit = 0.5;
  Simulator sim(s, 1);
  for (int i = 0; i < 9; ++i) sim.step();
  EXPECT_FALSE(sim.timeLimitReached());
  sim.step();
  EXPECT_TRUE(sim.timeLimitReached());
  sim.step();
  EXPECT_EQ(sim.robotState().step, 11u);
}

}  // namespace
}  // namespace rimp::sim
