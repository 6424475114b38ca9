// The behaviours alone, on a context built from the parts (no executor, no simulator): what
// each one asks for (plans, gripper commands, motion) and how it ends.
#include "world.hpp"

#include "rimp/reactive/behaviours/carry_release.hpp"
#include "rimp/reactive/behaviours/disassemble.hpp"
#include "rimp/reactive/behaviours/grasp.hpp"
#include "rimp/reactive/behaviours/recovery.hpp"

#include <gtest/gtest.h>

namespace {

using rimp::geometry::Pose2;
using rimp::geometry::Vec2;
using namespace rimp::reactive;

struct Parts {
  explicit Parts(const rimp::scenario::Knowledge& knowledge, ExecutorParams p = {})
      : k(knowledge), params(std::move(p)),
        controller(k.workspace.boundary, k.robot.radius, ReactiveParams::fromScenario(k.robot, k.controller)),
        tracker(k, params.held_covariance), map(k, params), ctx(k, params, controller, tracker, map) {
    std::vector<rimp::geometry::Polygon> familiar;
    for (const auto& w : k.workspace.known) familiar.push_back(w.vertices);
    std::vector<double> radii;
    for (const auto& o : k.objects) radii.push_back(o.radius);
    controller.setFamiliarPolygons(familiar, radii);
  }
  StepInput input(const Pose2& pose, int held = 0, double t = 0.0) const {
    StepInput in;
    in.time = t;
    in.pose = pose;
    in.held_object = held;
    in.scan = rimp::test::scanOf(pose, {});
    return in;
  }
  rimp::scenario::Knowledge k;
  ExecutorParams params;
  ReactiveController controller;
  BeliefTracker tracker;
  SensedMap map;
  ExecutionContext ctx;
};

TEST(GraspBehaviour, AsksForAPlanThenFailsWithTheplannersReason) {
  Parts p(rimp::test::world());
  GraspBehaviour g(1);
  StepOutput out;
  const auto in = p.input({{1.0, 1.0}, 0.0});
  EXPECT_EQ(g.tick(p.ctx, in, out), BehaviourState::Running);
  ASSERT_TRUE(out.plan_request);
  EXPECT_EQ(out.plan_request->request.object_id, 1);
  EXPECT_EQ(out.plan_request->reason, PlanReason::Initial);
  EXPECT_TRUE(g.waitingForPeer());
  rimp::plan::PlanResult none;
  none.outcome = rimp::plan::PlanOutcome::infeasible;
  none.reason = "no way";
  g.onPlan(p.ctx, out.plan_request->request_id + 7, none);  // stale: ignored
  EXPECT_TRUE(g.waitingForPeer());
  g.onPlan(p.ctx, out.plan_request->request_id, none);
  StepOutput out2;
  EXPECT_EQ(g.tick(p.ctx, in, out2), BehaviourState::Failed);
  EXPECT_EQ(g.result().reason, FailureReason::NoPlan);
  EXPECT_NE(g.result().message.find("no way"), std::string::npos);
}

TEST(GraspBehaviour, WithoutInformativePlanningDrivesToAGraspPointAtThePriorMean) {
  ExecutorParams params;
  params.informative = false;
  Parts p(rimp::test::world(), params);
  GraspBehaviour g(1);
  StepOutput out;
  EXPECT_EQ(g.tick(p.ctx, p.input({{1.0, 1.0}, M_PI / 2}), out), BehaviourState::Again);
  EXPECT_EQ(g.phase(), GraspBehaviour::Phase::Approach);
  EXPECT_EQ(g.tick(p.ctx, p.input({{1.0, 1.0}, M_PI / 2}), out), BehaviourState::Running);
  EXPECT_FALSE(out.plan_request);
  EXPECT_GT(out.v, 0.0) << "moving towards the object";
}

TEST(GraspBehaviour, FailsWhileHoldingAnotherObjectAndSucceedsOnceHeld) {
  Parts p(rimp::test::world());
  GraspBehaviour g(1);
  StepOutput out;
  EXPECT_EQ(g.tick(p.ctx, p.input({{1.0, 1.0}, 0.0}, 1), out), BehaviourState::Succeeded);
  GraspBehaviour h(1);
  EXPECT_EQ(h.tick(p.ctx, p.input({{1.0, 1.0}, 0.0}, 2), out), BehaviourState::Failed);
  EXPECT_EQ(h.result().reason, FailureReason::Gripper);
}

TEST(GraspPoint, IsOnTheRingClearOfTheWallAndNearestTheRobot) {
  Parts p(rimp::test::world());
  const auto c = graspPoint(p.ctx, 1, Vec2(4.5, 3.0), Vec2(1.0, 3.0));  // 0.5 m west of the wall
  ASSERT_TRUE(c);
  EXPECT_NEAR((*c - Vec2(4.5, 3.0)).norm(), 0.25 + 0.2 + p.params.approach_margin, 1e-9);
  EXPECT_TRUE(p.map.freeForDisk(*c, 0.25 + p.params.grasp_clearance, 1, p.tracker.beliefs()));
  EXPECT_LT(c->x(), 4.5);
  // The failed one is not offered again.
  const auto d = graspPoint(p.ctx, 1, Vec2(4.5, 3.0), Vec2(1.0, 3.0), {*c});
  ASSERT_TRUE(d);
  EXPECT_GT((*d - *c).norm(), p.params.failed_approach_radius);
}

TEST(CarryRelease, SetDownCommandsTheGripperBacksOffAndSucceeds) {
  Parts p(rimp::test::world());
  auto b = CarryReleaseBehaviour::setDown(1);
  StepOutput out;
  const Pose2 pose{{3.0, 3.0}, 0.0};
  EXPECT_EQ(b->tick(p.ctx, p.input(pose, 1), out), BehaviourState::Running);
  ASSERT_TRUE(out.gripper);
  EXPECT_FALSE(out.gripper->grasp);
  EXPECT_TRUE(b->waitingForPeer());
  b->onGripper(out.gripper->command_id, true, "");
  StepOutput o2;
  EXPECT_EQ(b->tick(p.ctx, p.input(pose, 0, 0.05), o2), BehaviourState::Running);
  EXPECT_LT(o2.v, 0.0) << "the reverse law backs off";
  StepOutput o3;
  EXPECT_EQ(b->tick(p.ctx, p.input({{2.8, 3.0}, 0.0}, 0, 1.0), o3), BehaviourState::Succeeded);
}

TEST(CarryRelease, ARefusedReleaseFails) {
  Parts p(rimp::test::world());
  auto b = CarryReleaseBehaviour::setDown(1);
  StepOutput out;
  b->tick(p.ctx, p.input({{3.0, 3.0}, 0.0}, 1), out);
  b->onGripper(out.gripper->command_id, false, "stuck");
  EXPECT_EQ(b->tick(p.ctx, p.input({{3.0, 3.0}, 0.0}, 1), out), BehaviourState::Failed);
  EXPECT_EQ(b->result().reason, FailureReason::Gripper);
}

TEST(CarryRelease, ReleasingOnAnOccupiedTargetStartsFixMode) {
  Parts p(rimp::test::world());
  // Object 2 sits at r1's centroid; the robot carries object 1 towards it.
  CarryReleaseBehaviour b(1, p.k.region("r1")->centroid(), true);
  StepInput in = p.input({{3.0, 3.0}, 0.0}, 1);
  p.tracker.update(in.pose, 1, {});
  StepOutput out;
  EXPECT_EQ(b.tick(p.ctx, in, out), BehaviourState::Running);
  EXPECT_EQ(p.ctx.status.fix_episodes, 1);
  EXPECT_EQ(out.v, 0.0);
  // The first step of DisassembleObject: set object 1 down.
  StepOutput o2;
  b.tick(p.ctx, in, o2);
  ASSERT_TRUE(o2.gripper);
  EXPECT_FALSE(o2.gripper->grasp);
  EXPECT_EQ(o2.gripper->object, 1);
}

TEST(Disassemble, TheBlockerAndADropPointAwayFromTheReleaseAndOutOfRegions) {
  Parts p(rimp::test::world());
  const Vec2 goal = p.k.region("r1")->centroid();
  EXPECT_EQ(blockerOf(p.ctx, 1, goal, Vec2(3, 3), false), 2);
  const auto drop = dropPoint(p.ctx, 2, Vec2(3.0, 3.0), goal);
  ASSERT_TRUE(drop);
  EXPECT_GT((*drop - goal).norm(), 2.0 * (0.25 + 0.2));
  EXPECT_GT(rimp::geometry::signedDistance(p.k.region("r1")->polygon, *drop), 0.2);
  EXPECT_TRUE(p.map.freeForDisk(*drop, 0.2 + p.params.fix_clearance, 2, p.tracker.beliefs()));
}

TEST(BackUp, StartsOnlyWhenPressedAgainstSomethingAndReverses) {
  Parts p(rimp::test::world());
  BackUp b;
  StepInput in = p.input({{3.0, 3.0}, 0.0});
  EXPECT_FALSE(b.startIfPressed(p.ctx, in));
  in.scan = rimp::test::scanOf(in.pose, {{Vec2(3.28, 2.0), Vec2(3.28, 4.0)}});  // 3 cm ahead
  EXPECT_TRUE(b.startIfPressed(p.ctx, in));
  StepOutput out;
  EXPECT_EQ(b.step(p.ctx, in, out), BackUp::State::Running);
  EXPECT_LT(out.v, 0.0);
  in.pose.position = Vec2(2.6, 3.0);  // moved the recovery distance
  EXPECT_EQ(b.step(p.ctx, in, out), BackUp::State::Finished);
  EXPECT_EQ(b.step(p.ctx, in, out), BackUp::State::Idle);
}

}  // namespace

namespace {

// Issue 10, problem 1: at x* with the object not localized, a new request from the same start
// with the same priors and map would only bring back the same plan. It is never sent: the grasp
// reports the evidence instead (today's executor sent 10 such requests).
TEST(GraspBehaviour, ARequestIdenticalToThePreviousOneIsNeverSent) {
  Parts p(rimp::test::world());
  const auto at = graspPoint(p.ctx, 1, p.tracker.belief(1)->mean, Vec2(1.0, 1.0));
  ASSERT_TRUE(at);
  const Vec2 d = p.tracker.belief(1)->mean - *at;
  const Pose2 pose{*at, std::atan2(d.y(), d.x())};
  GraspBehaviour g(1);
  StepOutput out;
  g.tick(p.ctx, p.input(pose), out);
  ASSERT_TRUE(out.plan_request);
  // The planner's answer: measure where you stand, then x* right here.
  rimp::plan::PlanResult plan;
  plan.outcome = rimp::plan::PlanOutcome::found;
  rimp::plan::PlannedWaypoint w0, xs;
  w0.position = xs.position = *at;
  w0.mu_offline = xs.mu_offline = p.tracker.belief(1)->mean;
  w0.det_sigma_offline = xs.det_sigma_offline = 1e-4;
  xs.is_grasp_point = true;
  plan.waypoints = {w0, xs};
  g.onPlan(p.ctx, out.plan_request->request_id, plan);
  int requests = 1;
  BehaviourState s = BehaviourState::Running;
  for (int k = 0; k < 20 && s != BehaviourState::Failed; ++k) {
    StepOutput o;
    s = g.tick(p.ctx, p.input(pose, 0, 0.05 * (k + 1)), o);
    while (s == BehaviourState::Again) s = g.tick(p.ctx, p.input(pose, 0, 0.05 * (k + 1)), o);
    if (o.plan_request) {
      ++requests;
      g.onPlan(p.ctx, o.plan_request->request_id, plan);
    }
  }
  EXPECT_EQ(requests, 1) << "an identical request was sent again";
  ASSERT_EQ(s, BehaviourState::Failed);
  EXPECT_EQ(g.result().reason, FailureReason::CannotLocalize);
  EXPECT_NE(g.result().message.find("would repeat request"), std::string::npos) << g.result().message;
}

}  // namespace

namespace fixmode {

// Three objects and two regions (r1 holds two objects side by side, r2 only one); object 1 is
// the carried one, object 2 stands on r1's centre, object 3 at `third`.
rimp::scenario::Knowledge world(const std::string& third) {
  return rimp::scenario::parseKnowledge(R"(
robot: {radius: 0.25, v_max: 0.4, omega_max: 1.0, initial_pose: [1.0, 1.0, 0.0]}
sensor: {range: 3.0, rays: 101}
workspace:
  boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]
regions:
  - {name: r1, polygon: [[2.2, 2.2], [3.8, 2.2], [3.8, 3.0], [2.2, 3.0]]}
  - {name: r2, polygon: [[7.8, 7.8], [8.3, 7.8], [8.3, 8.3], [7.8, 8.3]]}
objects:
  - {id: 1, radius: 0.2, prior: {mean: [5, 5], covariance: [[1e-6, 0], [0, 1e-6]]}}
  - {id: 2, radius: 0.2, prior: {mean: [3.0, 2.6], covariance: [[1e-6, 0], [0, 1e-6]]}}
  - {id: 3, radius: 0.2, prior: {mean: )" + third + R"(, covariance: [[1e-6, 0], [0, 1e-6]]}}
task: F(grasp_1 && F release_1_r2)
truth:
  objects: [{id: 1, position: [5, 5]}, {id: 2, position: [3.0, 2.6]}, {id: 3, position: )" + third + R"(}]
)",
                                        "fixmode.yaml");
}

}  // namespace fixmode

TEST(Disassemble, AStalledCarryBlamesAnObjectTheTaskPlacedOnlyWhenNoOtherIsNear) {
  // The carried body's centre at (3.0, 3.3): object 2 at a gap of 0.3 m, object 3 at 0.35 m.
  const Vec2 centre(3.0, 3.3), goal(8.05, 8.05);
  {
    Parts p(fixmode::world("[3.0, 4.05]"));
    EXPECT_EQ(blockerOf(p.ctx, 1, goal, centre, true), 2) << "the nearest, nothing placed";
    p.tracker.setTaskRegion(2, "r1");
    EXPECT_EQ(blockerOf(p.ctx, 1, goal, centre, true), 3) << "2 stands where the task put it; 3 is near too";
    EXPECT_FALSE(blockerOf(p.ctx, 1, goal, centre, false)) << "no stall, nothing on the target";
  }
  {
    Parts p(fixmode::world("[6.0, 3.0]"));  // 3 far away
    p.tracker.setTaskRegion(2, "r1");
    EXPECT_EQ(blockerOf(p.ctx, 1, goal, centre, true), 2) << "the only object near, settled or not";
  }
}

TEST(CarryRelease, AnObjectTheTaskPutOnTheTargetStaysAndTheReleaseGoesToAnotherSpotOfTheRegion) {
  Parts p(fixmode::world("[6.0, 3.0]"));
  p.tracker.setTaskRegion(2, "r1");  // object 2 was released on r1's centre by the task
  const Vec2 centroid = p.k.region("r1")->centroid();
  CarryReleaseBehaviour b(1, centroid, true);
  StepInput in = p.input({{5.0, 5.0}, 0.0}, 1);
  p.tracker.update(in.pose, 1, {});
  StepOutput out;
  EXPECT_EQ(b.tick(p.ctx, in, out), BehaviourState::Running);
  EXPECT_EQ(p.ctx.status.fix_episodes, 0) << "no Fix mode for an object the task placed";
  ASSERT_TRUE(b.target());
  const Vec2 spot = *b.target();
  EXPECT_LE(rimp::geometry::signedDistance(p.k.region("r1")->polygon, spot), 0.0) << "still in r1";
  EXPECT_GE((spot - p.tracker.belief(2)->mean).norm(), 0.2 + 0.2 + p.params.blocker_release_margin);
  EXPECT_FALSE(occupiesTarget(p.ctx, 1, 2, spot));
}

TEST(CarryRelease, AnObjectTheTaskPutOnATargetWithNoOtherSpotIsNotMovedTheReleaseIsBlocked) {
  Parts p(fixmode::world("[6.0, 3.0]"));
  // Object 3 released by the task on r2's centre; r2 has room for one object only.
  p.tracker.update({{7.6, 8.05}, 0.0}, 3, {});  // held: in front of the gripper
  p.tracker.update({{7.6, 8.05}, 0.0}, 0, {});  // released there
  p.tracker.setTaskRegion(3, "r2");
  ASSERT_LT((p.tracker.belief(3)->mean - p.k.region("r2")->centroid()).norm(), 0.01);
  CarryReleaseBehaviour b(1, p.k.region("r2")->centroid(), true);
  StepInput in = p.input({{5.0, 5.0}, 0.0}, 1);
  p.tracker.update(in.pose, 1, {});
  StepOutput out;
  EXPECT_EQ(b.tick(p.ctx, in, out), BehaviourState::Failed);
  EXPECT_EQ(b.result().reason, FailureReason::Blocked);
  EXPECT_NE(b.result().message.find("where the task put it"), std::string::npos) << b.result().message;
  EXPECT_EQ(p.ctx.status.fix_episodes, 0);
}
