#include "rimp/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim_fixtures.hpp"

namespace rimp::sim {
namespace {

using geometry::Vec2;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

GripperResult grasp(Simulator& sim, int id) { return sim.grip({GripperAction::Grasp, id}); }
GripperResult release(Simulator& sim, int id) { return sim.grip({GripperAction::Release, id}); }

// Robot at (2.5, 5) facing +x; object 1 (radius 0.2) at (3, 5): gap 0.05 <= tolerance 0.1.
scenario::ScenarioWithTruth touching(double psi = 0.0) {
  auto s = test::room(10.0, 10.0, {2.5, 5.0}, psi);
  test::addObject(s, 1, 0.2, {3.0, 5.0});
  test::addObject(s, 2, 0.2, {2.5, 7.0});
  return s;
}

TEST(Gripper, GraspIsRefusedWhenTheBodyDoesNotTouchTheObject) {
  auto s = touching();
  s.knowledge.robot.initial_pose.position = {2.0, 5.0};  // gap 0.55
  Simulator sim(s, 1);
  const GripperResult r = grasp(sim, 1);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(contains(r.reason, "not touching")) << r.reason;
  EXPECT_EQ(sim.robotState().held_object, 0);
  EXPECT_EQ(sim.robotState().gripper, GripperState::Open);
  EXPECT_EQ(sim.objectTruePosition(1), Vec2(3.0, 5.0));
  EXPECT_EQ(sim.summary().refused_grasps, 1u);
}

TEST(Gripper, GraspIsRefusedWhenTheRobotDoesNotFaceTheObject) {
  Simulator side(touching(M_PI / 2), 1);  // object at bearing -90 degrees
  const GripperResult r = grasp(side, 1);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(contains(r.reason, "not facing")) << r.reason;
  Simulator slanted(touching(0.3), 1);  // bearing -0.3 rad, within grasp_facing 0.35
  EXPECT_TRUE(grasp(slanted, 1).success);
}

TEST(Gripper, GraspIsRefusedWhileHoldingOrForAnUnknownObject) {
  Simulator sim(touching(), 1);
  EXPECT_FALSE(grasp(sim, 9).success);
  EXPECT_TRUE(contains(grasp(sim, 9).reason, "no object with id 9"));
  ASSERT_TRUE(grasp(sim, 1).success);
  const GripperResult again = grasp(sim, 2);
  EXPECT_FALSE(again.success);
  EXPECT_TRUE(contains(again.reason, "already holding object 1")) << again.reason;
  EXPECT_EQ(sim.robotState().held_object, 1);
  EXPECT_EQ(sim.summary().grasps, 1u);
  EXPECT_EQ(sim.summary().refused_grasps, 3u);
}

TEST(Gripper, GraspIsRefusedWhenTheHeldObjectWouldCollide) {
  auto s = touching(0.34);
  test::addUnknownDisk(s, "rock", {3.0, 5.5}, 0.2);  // 0.1 m from object 1 where it lies
  Simulator sim(s, 1);
  const GripperResult r = grasp(sim, 1);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(contains(r.reason, "unknown obstacle 'rock'")) << r.reason;
  EXPECT_EQ(sim.objectTruePosition(1), Vec2(3.0, 5.0));
}

TEST(Gripper, HeldObjectMovesRigidlyInFrontOfTheRobot) {
  Simulator sim(touching(), 1);
  ASSERT_TRUE(grasp(sim, 1).success);
  EXPECT_EQ(sim.robotState().gripper, GripperState::Holding);
  const double reach = 0.25 + 0.2;  // r + rho: held touching the front of the body
  EXPECT_NEAR((sim.objectTruePosition(1) - Vec2(2.5 + reach, 5.0)).norm(), 0.0, 1e-12);
  sim.setCommand(0.3, 0.5);
  for (int k = 0; k < 60; ++k) {
    ASSERT_FALSE(sim.step().collision);
    const auto pose = sim.robotState().pose;
    const Vec2 expected = pose.position + reach * Vec2(std::cos(pose.psi), std::sin(pose.psi));
    ASSERT_NEAR((sim.objectTruePosition(1) - expected).norm(), 0.0, 1e-12) << "step " << k;
  }
  EXPECT_EQ(sim.robotState().held_object, 1);
}

TEST(Gripper, CarriedObjectIsNeitherMeasuredNorScanned) {
  auto s = touching();
  s.knowledge.sensor.rays = 1;  // one ray, straight ahead
  s.knowledge.sensor.fov = 0.1;
  s.knowledge.sensor.range = 10.0;
  Simulator sim(s, 1);
  EXPECT_NEAR(sim.scan().ranges[0], 3.0 - 0.2 - 2.5, 1e-9);  // object 1 in front
  bool measured = false;
  for (const auto& m : sim.cameraMeasurements()) measured |= m.object_id == 1;
  EXPECT_TRUE(measured);
  ASSERT_TRUE(grasp(sim, 1).success);
  EXPECT_NEAR(sim.scan().ranges[0], 10.0 - 2.5, 1e-9);  // straight through to the wall
  for (const auto& m : sim.cameraMeasurements()) EXPECT_NE(m.object_id, 1);
}

TEST(Gripper, CarriedObjectCollisionsAreDetected) {
  auto s = test::room(10.0, 10.0, {8.0, 5.0}, 0.0);
  test::addObject(s, 1, 0.2, {8.5, 5.0});
  Simulator sim(s, 1);
  ASSERT_TRUE(grasp(sim, 1).success);  // held at (8.45, 5): 1.35 m from the wall x = 10
  sim.setCommand(0.4, 0.0);
  StepReport report;
  int steps = 0;
  while (!(report = sim.step()).collision && steps < 200) ++steps;
  EXPECT_EQ(report.body, "held object 1");
  EXPECT_EQ(report.with, "wall");
  EXPECT_EQ(steps, 67);  // 67 * 0.02 = 1.34 m; the 68th step would penetrate
  EXPECT_GE(sim.summary().min_obstacle_clearance, -kContactTolerance);
}

TEST(Gripper, ReleaseSetsTheObjectDownWhereItIsHeld) {
  Simulator sim(touching(), 1);
  EXPECT_TRUE(contains(release(sim, 1).reason, "holding nothing"));
  ASSERT_TRUE(grasp(sim, 1).success);
  sim.setCommand(0.4, 0.0);
  for (int k = 0; k < 50; ++k) sim.step();  // 1 m forward
  const GripperResult wrong = release(sim, 2);
  EXPECT_FALSE(wrong.success);
  EXPECT_TRUE(contains(wrong.reason, "holding object 1")) << wrong.reason;
  const Vec2 held_at = sim.objectTruePosition(1);
  EXPECT_NEAR((held_at - Vec2(3.95, 5.0)).norm(), 0.0, 1e-9);
  ASSERT_TRUE(release(sim, 1).success);
  EXPECT_EQ(sim.robotState().held_object, 0);
  EXPECT_EQ(sim.robotState().gripper, GripperState::Open);
  EXPECT_EQ(sim.objectTruePosition(1), held_at);
  // Touching it, the robot can turn away and back off; the object stays.
  sim.setCommand(0.0, 1.0);
  for (int k = 0; k < 20; ++k) EXPECT_FALSE(sim.step().collision);
  sim.setCommand(-0.4, 0.0);
  for (int k = 0; k < 20; ++k) EXPECT_FALSE(sim.step().collision);
  EXPECT_EQ(sim.objectTruePosition(1), held_at);
  bool measured = false;
  for (const auto& m : sim.cameraMeasurements()) measured |= m.object_id == 1;
  EXPECT_TRUE(measured);
  const Summary summary = sim.summary();
  EXPECT_EQ(summary.collisions, 0u);
  EXPECT_EQ(summary.releases, 1u);
  EXPECT_EQ(summary.refused_releases, 2u);
  EXPECT_EQ(summary.gripper_events.size(), 4u);
  EXPECT_EQ(sim.summaryJson()["gripper"]["releases"], 1);
}

TEST(Gripper, RobotCannotDriveIntoAReleasedObject) {
  Simulator sim(touching(), 1);
  ASSERT_TRUE(grasp(sim, 1).success);
  ASSERT_TRUE(release(sim, 1).success);
  sim.setCommand(0.1, 0.0);
  const StepReport r = sim.step();
  EXPECT_TRUE(r.collision);
  EXPECT_EQ(r.with, "object 1");
}

}  // namespace
}  // namespace rimp::sim
