// The behaviours alone, on a context built from the parts (no executor, no simulator): what
// each one asks for (plans, gripper commands, motion) and how it ends.
#include "context_parts.hpp"
#include "world.hpp"

#include "rimp/reactive/behaviours/carry_release.hpp"
#include "rimp/reactive/behaviours/disassemble.hpp"
#include "rimp/reactive/behaviours/grasp.hpp"
#include "rimp/reactive/behaviours/recovery.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

namespace {

using rimp::geometry::Pose2;
using rimp::geometry::Vec2;
using namespace rimp::reactive;

struct Parts : rimp::test::ContextParts {
  explicit Parts(const rimp::scenario::Knowledge& knowledge, ExecutorParams p = {})
      : ContextParts(knowledge, std::move(p), Misses::kFromSettings) {}
  StepInput input(const Pose2& pose, int held = 0, double t = 0.0) const { return rimp::test::inputAt(pose, held, t); }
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

// Runs a grasp with the robot never moving (something the scan does not show holds it) until
// it ends; returns its result.
BehaviourResult graspThatNeverMoves(Parts& p, GraspBehaviour& g, const Pose2& pose) {
  for (double t = 0.0; t < 300.0; t += 0.1) {
    StepOutput out;
    BehaviourState s = g.tick(p.ctx, p.input(pose, 0, t), out);
    for (int k = 0; k < 8 && s == BehaviourState::Again; ++k) s = g.tick(p.ctx, p.input(pose, 0, t), out);
    if (s == BehaviourState::Failed || s == BehaviourState::Succeeded) return g.result();
  }
  return {FailureReason::None, "still running"};
}

// A blocked action is retried by the symbolic controller (or Fix mode grasps the same blocker
// again): the new grasp drove to the same nearest grasp points and failed the same way, over
// and over until the time limit. The points whose approach failed stay excluded for the object
// while it stands where they failed.
TEST(GraspBehaviour, ARetriedGraspDoesNotDriveToTheGraspPointsWhoseApproachFailedBefore) {
  ExecutorParams params;
  params.informative = false;  // straight to the approach
  Parts p(rimp::test::world(), params);
  const Pose2 pose{{2.0, 5.5}, M_PI / 2};
  GraspBehaviour first(1);
  const BehaviourResult a = graspThatNeverMoves(p, first, pose);
  ASSERT_EQ(a.reason, FailureReason::Unreachable) << a.message;
  GraspBehaviour again(1);
  const BehaviourResult b = graspThatNeverMoves(p, again, pose);
  ASSERT_EQ(b.reason, FailureReason::Unreachable) << b.message;
  EXPECT_NE(a.message, b.message) << "the retry failed at the same grasp point";
  const auto failed = p.ctx.failedApproaches(1);
  ASSERT_EQ(failed.size(), 2u * (params.max_grip_retries + 1));
  const std::size_t n = failed.size() / 2;
  for (std::size_t i = n; i < failed.size(); ++i)
    for (std::size_t j = 0; j < n; ++j)
      EXPECT_GT((failed[i] - failed[j]).norm(), params.failed_approach_radius) << i << " vs " << j;
  // Once the object is elsewhere, they lapse.
  p.tracker.update(pose, 1, {});
  p.tracker.update({{6.0, 8.0}, 0.0}, 0, {});
  EXPECT_TRUE(p.ctx.failedApproaches(1).empty());
}

// Issue 10 (rooms-hard): an object 1 cm from a wall, gripped from where the held object would
// overlap the wall: rimp-sim refused, and every retry drove back to the same grasp point (the
// nearest) and was refused again. A refused grip counts as a failed approach of that point.
TEST(GraspBehaviour, ARefusedGripIsTriedAgainFromAnotherSide) {
  ExecutorParams params;
  params.informative = false;  // straight to the approach
  Parts p(rimp::test::world(), params);
  const Vec2 mu = p.tracker.belief(1)->mean;
  const auto first = graspPoint(p.ctx, 1, mu, Vec2(1.0, 1.0));
  ASSERT_TRUE(first);
  const Vec2 d = mu - *first;
  const Pose2 pose{*first, std::atan2(d.y(), d.x())};  // there, facing the object
  GraspBehaviour g(1);
  StepOutput out;
  for (int k = 0; k < 10 && !out.gripper; ++k) {
    out = StepOutput{};
    g.tick(p.ctx, p.input(pose, 0, 0.1 * k), out);
  }
  ASSERT_TRUE(out.gripper) << "no grip at the grasp point";
  g.onGripper(out.gripper->command_id, false, "held there it would collide with known polygon 'wall'");
  StepOutput again;
  EXPECT_EQ(g.tick(p.ctx, p.input(pose, 0, 1.0), again), BehaviourState::Running);
  EXPECT_EQ(g.phase(), GraspBehaviour::Phase::Approach);
  const auto failed = p.ctx.failedApproaches(1);
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_LT((failed[0] - *first).norm(), 1e-9);
  const auto next = graspPoint(p.ctx, 1, mu, pose.position, failed);
  ASSERT_TRUE(next);
  EXPECT_GT((*next - *first).norm(), params.failed_approach_radius);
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

// Two rooms: a wall at x = 5..5.4 with a 0.76 m doorway (y 4.42..5.18); object 1 west, object 2
// just past the doorway; `known` adds familiar polygons.
rimp::scenario::Knowledge doorwayWorld(const std::string& known = "") {
  return rimp::scenario::parseKnowledge(R"(
robot: {radius: 0.25, v_max: 0.4, omega_max: 1.0, initial_pose: [1.0, 1.0, 0.0]}
sensor: {range: 3.0, rays: 101}
workspace:
  boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]
  known:
    - {name: south, vertices: [[5, 0], [5.4, 0], [5.4, 4.42], [5, 4.42]]}
    - {name: north, vertices: [[5, 5.18], [5.4, 5.18], [5.4, 10], [5, 10]]}
)" + known + R"(
regions:
  - {name: r1, polygon: [[7.5, 1], [9, 1], [9, 2.5], [7.5, 2.5]]}
objects:
  - {id: 1, radius: 0.2, prior: {mean: [3.5, 4.8], covariance: [[1e-6, 0], [0, 1e-6]]}}
  - {id: 2, radius: 0.2, prior: {mean: [6.0, 4.8], covariance: [[1e-6, 0], [0, 1e-6]]}}
task: F(grasp_1 && F release_1_r1)
truth:
  objects: [{id: 1, position: [3.5, 4.8]}, {id: 2, position: [6.0, 4.8]}]
)",
                                        "doorway.yaml");
}

// Issue 10 (rooms): the grasp point nearest in a straight line lay where the robot could not
// get (past an object in a doorway, behind a wall), and every approach to it stalled. In a pen
// open to the north, with the robot south of it, the nearest points inside the pen's south end
// are the farthest by the way in; the point chosen is on the north side.
TEST(GraspPoint, TakesTheShortestWayInNotTheNearestPointBehindAWall) {
  Parts p(rimp::scenario::parseKnowledge(R"(
robot: {radius: 0.25, v_max: 0.4, omega_max: 1.0, initial_pose: [4.0, 1.5, 1.57]}
sensor: {range: 3.0, rays: 101}
workspace:
  boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]
  known:
    - {name: pen_w, vertices: [[3, 3], [3.2, 3], [3.2, 6], [3, 6]]}
    - {name: pen_e, vertices: [[4.8, 3], [5, 3], [5, 6], [4.8, 6]]}
    - {name: pen_s, vertices: [[3.2, 3], [4.8, 3], [4.8, 3.2], [3.2, 3.2]]}
regions:
  - {name: r1, polygon: [[7.5, 1], [9, 1], [9, 2.5], [7.5, 2.5]]}
objects:
  - {id: 1, radius: 0.2, prior: {mean: [4.0, 3.9], covariance: [[1e-6, 0], [0, 1e-6]]}}
task: F(grasp_1 && F release_1_r1)
truth:
  objects: [{id: 1, position: [4.0, 3.9]}]
)",
                                         "pen.yaml"));
  const Vec2 object(4.0, 3.9), robot(4.0, 1.5);
  const auto c = graspPoint(p.ctx, 1, object, robot);
  ASSERT_TRUE(c);
  EXPECT_GT(c->y(), object.y()) << "chose " << rimp::geometry::toString(*c) << ", the far end of the way in";
  EXPECT_TRUE(graspPoseFits(p.ctx, 1, object, *c, p.params.grasp_clearance));
}

// Fix mode's question before setting the carried object down (issue 10, rooms): with object 1
// in the doorway, no grasp point of object 2 past it can be reached from the west room; with
// object 1 elsewhere, one can.
TEST(GraspPoint, AnObjectSetDownInADoorwayCutsOffTheGraspPointsPastIt) {
  Parts p(doorwayWorld());
  const Vec2 robot(3.5, 4.0);
  auto beliefs = p.tracker.beliefs();
  EXPECT_TRUE(graspReachable(p.ctx, 2, robot, beliefs));
  for (auto& b : beliefs)
    if (b.id == 1) b.mean = Vec2(5.2, 4.8);  // in the doorway
  EXPECT_FALSE(graspReachable(p.ctx, 2, robot, beliefs));
}

// x** for an object held in a doorway: the cells there do not clear the carried pair with the
// path margin, so a search with it reached nothing and there was no x** at all (issue 10,
// rooms: Fix mode then set the object down in the doorway); the carry's narrow clearance, the
// one that got the pair there, finds a spot, off the way to the goal.
TEST(DropPoint, AnObjectHeldInADoorwayStillHasAPlaceToGo) {
  Parts p(doorwayWorld());
  const Pose2 pose{{4.75, 4.8}, 0.0};  // the robot in the doorway's west mouth, object 1 in it
  p.tracker.update(pose, 1, {});
  const Vec2 held = p.tracker.belief(1)->mean;
  ASSERT_GT(held.x(), 5.0);
  const Vec2 goal(6.0, 4.8);
  const auto drop = dropPoint(p.ctx, 1, pose.position, goal);
  ASSERT_TRUE(drop) << "no x** for the object held at " << rimp::geometry::toString(held);
  EXPECT_TRUE(p.map.freeForDisk(*drop, 0.2 + p.params.fix_clearance, 1, p.tracker.beliefs()));
  EXPECT_GT((*drop - goal).norm(), 2.0 * (0.25 + 0.2) + 0.2);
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

// The planner's answer from a grasp point: measure where you stand, then x* right here.
rimp::plan::PlanResult measureThenXStarHere(const Vec2& at, const Vec2& mean) {
  rimp::plan::PlanResult plan;
  plan.outcome = rimp::plan::PlanOutcome::found;
  rimp::plan::PlannedWaypoint w0, xs;
  w0.position = xs.position = at;
  w0.mu_offline = xs.mu_offline = mean;
  w0.det_sigma_offline = xs.det_sigma_offline = 1e-4;
  xs.is_grasp_point = true;
  plan.waypoints = {w0, xs};
  return plan;
}

// Issue 10, problem 1: at x* with the object not localized, a new request from the same start
// with the same priors and map would only bring back the same plan. It is never sent: the grasp
// reports the evidence instead (today's executor sent 10 such requests).
TEST(GraspBehaviour, ARequestIdenticalToThePreviousOneIsNeverSent) {
  // Without negative information the miss at x* leaves the belief as it was (the paper's filter):
  // the case where only the escalation stands between the executor and a replan loop.
  ExecutorParams params;
  params.negative_information = false;
  Parts p(rimp::test::world(), params);
  const auto at = graspPoint(p.ctx, 1, p.tracker.belief(1)->mean, Vec2(1.0, 1.0));
  ASSERT_TRUE(at);
  const Vec2 d = p.tracker.belief(1)->mean - *at;
  const Pose2 pose{*at, std::atan2(d.y(), d.x())};
  GraspBehaviour g(1);
  StepOutput out;
  g.tick(p.ctx, p.input(pose), out);
  ASSERT_TRUE(out.plan_request);
  const rimp::plan::PlanResult plan = measureThenXStarHere(*at, p.tracker.belief(1)->mean);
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

// Issue 10 (generated rooms-hard): x* reached facing away from the mean with a partial field of
// view; the request from there would repeat the last one, and the action failed "cannot
// localize" without the camera ever having looked at the mean. It turns to face the mean first;
// that view's miss changes the belief, and the next request carries it.
TEST(GraspBehaviour, AtXStarARepeatedRequestFirstTurnsTheCameraTowardsTheMean) {
  std::string yaml = rimp::test::worldYaml();
  const std::string sensor = "sensor: {range: 3.0, rays: 101}";
  yaml.replace(yaml.find(sensor), sensor.size(), "sensor: {range: 3.0, rays: 101, fov: 3.14159}");
  Parts p(rimp::scenario::parseKnowledge(yaml, "fov180.yaml"));
  // The view with its back to the object has been taken already (its miss applied): the
  // belief is what a request from here would carry again.
  auto backTo = [&](const Vec2& from) {
    const Vec2 d = p.tracker.belief(1)->mean - from;
    return Pose2{from, std::atan2(d.y(), d.x()) + M_PI};
  };
  const auto first = graspPoint(p.ctx, 1, p.tracker.belief(1)->mean, Vec2(1.0, 1.0));
  ASSERT_TRUE(first);
  p.ctx.lookedAndMissed(p.input(backTo(*first)), 1);
  const auto at = graspPoint(p.ctx, 1, p.tracker.belief(1)->mean, Vec2(1.0, 1.0));
  ASSERT_TRUE(at);
  ASSERT_LT((*at - *first).norm(), 0.5);  // the same viewpoint: no second miss from here
  Pose2 pose = backTo(*at);
  GraspBehaviour g(1);
  StepOutput out;
  g.tick(p.ctx, p.input(pose), out);
  ASSERT_TRUE(out.plan_request);
  const rimp::plan::PlanResult plan = measureThenXStarHere(*at, p.tracker.belief(1)->mean);
  g.onPlan(p.ctx, out.plan_request->request_id, plan);
  const double det_before = p.tracker.belief(1)->covariance.determinant();
  bool turned = false;
  int requests = 1;
  BehaviourState s = BehaviourState::Running;
  for (int k = 0; k < 400 && s != BehaviourState::Failed && requests == 1; ++k) {
    StepOutput o;
    const double t = 0.05 * (k + 1);
    s = g.tick(p.ctx, p.input(pose, 0, t), o);
    while (s == BehaviourState::Again) s = g.tick(p.ctx, p.input(pose, 0, t), o);
    if (o.v == 0.0 && o.omega != 0.0) turned = true;
    pose.psi = rimp::geometry::wrapAngle(pose.psi + o.omega * 0.05);  // turning in place
    if (o.plan_request) ++requests;
  }
  EXPECT_TRUE(turned);
  EXPECT_NE(s, BehaviourState::Failed) << g.result().message;
  EXPECT_EQ(requests, 2) << "no new request after looking towards the mean";
  EXPECT_LT(p.tracker.belief(1)->covariance.determinant(), det_before);  // the view facing the mean missed
}

}  // namespace

namespace {

// Issue 10, problem 5: a single stall while carrying was reported at once (today: Unreachable
// after the first 10 s without progress). The ladder runs first, each rung once by default:
// back off, another route around the stall, set down and grasp again from another side; only
// then is the action Blocked, with what was tried.
struct StallRun {
  std::vector<std::string> log;  // the rungs started, gripper commands, plan requests, in order
  bool reversed{false};          // the reverse law moved the robot
  BehaviourState end{BehaviourState::Running};
};

// Steps a carry with the robot never moving (something the scan does not show holds it), and
// answers the gripper (accepted) and plans (none found).
StallRun stallForever(Parts& p, CarryReleaseBehaviour& b, double seconds) {
  StallRun r;
  const Pose2 pose{{3.0, 3.0}, 0.0};
  int held = 1;
  std::string phase;
  for (double t = 0.0; t < seconds; t += 0.1) {
    StepInput in = p.input(pose, held, t);
    p.tracker.update(in.pose, held, {});
    StepOutput out;
    BehaviourState s = b.tick(p.ctx, in, out);
    for (int k = 0; k < 8 && s == BehaviourState::Again; ++k) s = b.tick(p.ctx, in, out);
    r.reversed = r.reversed || out.v < 0.0;
    if (p.ctx.status.phase != phase) {
      phase = p.ctx.status.phase;
      if (const auto at = phase.find("recovery ("); at != std::string::npos) r.log.push_back(phase.substr(at));
    }
    if (out.gripper) {
      r.log.push_back(out.gripper->grasp ? "grasp" : "release");
      b.onGripper(out.gripper->command_id, true, "");
      if (!out.gripper->grasp) held = 0;
    }
    if (out.plan_request) {
      r.log.push_back("plan");
      rimp::plan::PlanResult none;
      none.outcome = rimp::plan::PlanOutcome::infeasible;
      none.reason = "test: no plan";
      b.onPlan(p.ctx, out.plan_request->request_id, none);
    }
    if (s == BehaviourState::Failed || s == BehaviourState::Succeeded) {
      r.end = s;
      return r;
    }
  }
  return r;
}

TEST(RecoveryLadder, AStallWhileCarryingRunsEveryRungBeforeReportingBlocked) {
  Parts p(rimp::test::world());
  CarryReleaseBehaviour b(1, Vec2(2.0, 8.5), true);
  const StallRun r = stallForever(p, b, 200.0);
  ASSERT_EQ(r.end, BehaviourState::Failed) << "the ladder must end";
  EXPECT_EQ(b.result().reason, FailureReason::Blocked);
  // Rung 1 and rung 2 back off; rung 3 backs off, sets the object down, backs off from it and
  // asks for a plan to grasp it again from another side (none comes here), then for one to grasp
  // it from any side (so the symbolic controller's belief, the object held, would hold).
  ASSERT_EQ(r.log.size(), 6u);
  EXPECT_EQ(r.log[0], "recovery (back off)");
  EXPECT_EQ(r.log[1], "recovery (another route)");
  EXPECT_EQ(r.log[2], "recovery (set down and grasp again from another side)");
  EXPECT_EQ(r.log[3], "release");
  EXPECT_EQ(r.log[4], "plan");
  EXPECT_EQ(r.log[5], "plan");
  EXPECT_TRUE(r.reversed);
  EXPECT_EQ(p.ctx.avoid.size(), 1u) << "rung 2 routes the guide around the stalled spot";
  const std::string& m = b.result().message;
  for (const char* part : {"stall 1", ": back off", "stall 2", ": another route", "routing around", "stall 3",
                           ": set down and grasp again from another side", "setting it down at", "test: no plan"})
    EXPECT_NE(m.find(part), std::string::npos) << part << " missing in: " << m;
}

TEST(RecoveryLadder, TheRungsFollowTheirBoundsAndEndWithNoRungLeft) {
  ExecutorParams params;
  params.recovery_backoffs = 2;
  params.recovery_reroutes = 0;
  params.recovery_regrasps = 0;
  Parts p(rimp::test::world(), params);
  CarryReleaseBehaviour b(1, Vec2(2.0, 8.5), true);
  const StallRun r = stallForever(p, b, 200.0);
  ASSERT_EQ(r.end, BehaviourState::Failed);
  EXPECT_EQ(b.result().reason, FailureReason::Blocked);
  EXPECT_EQ(std::count(r.log.begin(), r.log.end(), "recovery (back off)"), 2);
  EXPECT_EQ(r.log.size(), 2u);
  EXPECT_EQ(std::count(r.log.begin(), r.log.end(), "release"), 0);
  EXPECT_TRUE(p.ctx.avoid.empty());
  EXPECT_NE(b.result().message.find("stall 3"), std::string::npos) << b.result().message;
  EXPECT_NE(b.result().message.find("no rung left"), std::string::npos) << b.result().message;
}

TEST(RecoveryLadder, AnotherRouteKeepsAwayFromTheStalledSpot) {
  Parts p(rimp::test::world());
  const Vec2 from(3.0, 3.0), goal(3.0, 8.5);
  const CarryRecovery::Stall stall{Vec2(2.55, 4.0), Vec2(3.0, 4.0), goal, 10.0};
  const auto a = rerouteAround(p.ctx, stall, from, 0.3, 1);
  ASSERT_TRUE(a);
  EXPECT_NEAR(a->radius, p.params.recovery_avoid_radius, 1e-9);
  EXPECT_TRUE(p.ctx.avoid.empty()) << "the probe leaves the context as it was";
  p.ctx.avoid.push_back(*a);
  bool found = false;
  const auto path = p.ctx.corridor(from, goal, 0.3, 1, found);
  ASSERT_TRUE(found);
  for (const auto& c : path) EXPECT_GE((c - a->centre).norm(), a->radius - 1e-9) << rimp::geometry::toString(c);
  // A stall next to the target leaves no room for a spot that keeps the target reachable.
  const CarryRecovery::Stall close{Vec2(3.0, 7.9), Vec2(3.0, 8.4), goal, 10.0};
  EXPECT_FALSE(rerouteAround(p.ctx, close, from, 0.3, 1));
}

TEST(RecoveryLadder, TheNewGraspSideExcludesTheHeldOne) {
  Parts p(rimp::test::world());
  const Vec2 centre(3.0, 3.0), robot(2.55, 3.0);  // held from the west
  const auto excluded = heldSide(p.ctx, 1, centre, robot);
  const auto point = graspPoint(p.ctx, 1, centre, robot, excluded);
  ASSERT_TRUE(point);
  const Vec2 d = *point - centre;
  const double turn = std::abs(rimp::geometry::wrapAngle(std::atan2(d.y(), d.x()) - M_PI));
  EXPECT_GE(turn, p.params.regrasp_turn - 0.05);
  EXPECT_FALSE(whyNotSetDown(p.ctx, 1, centre));
  EXPECT_TRUE(whyNotSetDown(p.ctx, 1, p.k.region("r1")->centroid() + Vec2(0.5, 0.0)));
}

}  // namespace

namespace {

// The ladder's back off does not reverse into what the map knows behind the robot: a field of
// view of 180 deg does not show the rear to the reverse law.
TEST(RecoveryLadder, NoBackOffIntoWhatTheMapKnowsBehind) {
  Parts p(rimp::test::world());
  EXPECT_TRUE(roomBehind(p.ctx, Pose2{{3.0, 3.0}, 0.0}, p.params.recovery_distance, 1));
  // The known wall (x 5 .. 5.4) lies 0.35 m behind a robot at x = 5.75 facing east.
  EXPECT_FALSE(roomBehind(p.ctx, Pose2{{5.75, 3.0}, 0.0}, p.params.recovery_distance, 1));
  EXPECT_TRUE(roomBehind(p.ctx, Pose2{{5.75, 3.0}, M_PI}, p.params.recovery_distance, 1));
}

}  // namespace

namespace {

// Ticks once, going on through instant transitions.
BehaviourState tickAll(GraspBehaviour& g, ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
  BehaviourState s = g.tick(ctx, in, out);
  for (int guard = 0; s == BehaviourState::Again && guard < 8; ++guard) s = g.tick(ctx, in, out);
  return s;
}

// A found plan for the grasp of object 1 from (1, 1): w(0) there, w(1) `w1_below` m straight
// below the mean `mu`, x* 0.48 m below it; every waypoint predicts det Sigma 0.01 about `mu`
// (after one reading from about 2.8 m, sigma 0.14 m: det about 4e-4).
rimp::plan::PlanResult planBelow(const Vec2& mu, double w1_below) {
  rimp::plan::PlanResult plan;
  plan.outcome = rimp::plan::PlanOutcome::found;
  rimp::plan::PlannedWaypoint w0, w1, xs;
  w0.position = Vec2(1.0, 1.0);
  w1.position = mu - Vec2(0.0, w1_below);
  xs.position = mu - Vec2(0.0, 0.48);
  xs.is_grasp_point = true;
  for (auto* w : {&w0, &w1, &xs}) {
    w->mu_offline = mu;
    w->det_sigma_offline = 0.01;
  }
  plan.waypoints = {w0, w1, xs};
  return plan;
}

// Issue 10, problem 2: 0.19 m short of w(1) (inside waypoint_tolerance) the robot is 3.02 m from
// the prior mean, beyond the 3 m range the planner's measurement from w(1) (2.83 m) counted on.
// Today's executor called w(1) visited there and fired condition (i) in an empty room with the
// mean on the truth. The waypoint counts only once its predicted measurement is taken.
TEST(GraspBehaviour, AWaypointCountsAsVisitedOnlyWhereItsPredictedMeasurementIsTaken) {
  Parts p(rimp::test::world());
  const Vec2 mu = p.tracker.belief(1)->mean;  // (2, 7), the truth too
  GraspBehaviour g(1);
  StepOutput out;
  tickAll(g, p.ctx, p.input({{1.0, 1.0}, M_PI / 2}), out);
  ASSERT_TRUE(out.plan_request);
  rimp::plan::PlanResult plan = planBelow(mu, 2.83);
  plan.waypoints[0].det_sigma_offline = p.tracker.belief(1)->covariance.determinant();
  const Vec2 w1 = plan.waypoints[1].position;
  g.onPlan(p.ctx, out.plan_request->request_id, plan);

  const Pose2 short_of{mu - Vec2(0.0, 3.02), M_PI / 2};
  ASSERT_LE((short_of.position - w1).norm(), p.k.controller.waypoint_tolerance);
  StepOutput o1;
  EXPECT_EQ(tickAll(g, p.ctx, p.input(short_of, 0, 0.1), o1), BehaviourState::Running);
  EXPECT_FALSE(o1.plan_request) << "a replanning condition fired at w(1) before its measurement was taken";
  EXPECT_EQ(g.phase(), GraspBehaviour::Phase::Follow);
  EXPECT_NE(p.ctx.status.phase.find("waypoint 1/1"), std::string::npos) << p.ctx.status.phase;
  EXPECT_GT(o1.v, 0.0) << "drives on towards w(1)";
  EXPECT_EQ(p.ctx.status.replans, 0);

  // 2.86 m from the object, which the camera reads: w(1) is visited and the plan holds.
  const Pose2 at{mu - Vec2(0.0, 2.86), M_PI / 2};
  StepInput in = p.input(at, 0, 0.6);
  CameraReading c;
  c.object_id = 1;
  c.y = Vec2(2.86, 0.0);
  c.R = Eigen::Matrix2d::Identity() * std::pow(0.05 * 2.86, 2);
  in.camera = {c};
  p.tracker.update(at, 0, in.camera);
  StepOutput o2;
  tickAll(g, p.ctx, in, o2);
  EXPECT_FALSE(o2.plan_request);
  EXPECT_EQ(g.phase(), GraspBehaviour::Phase::Approach) << "w(1) visited, on to x*";
  EXPECT_EQ(p.ctx.status.unmeasured_waypoints, 0);
}

// The measurement provably cannot be taken at w(k) (an obstacle sensed since the plan stands in
// the line of sight): w(k) is passed, and that is recorded with the condition that follows.
TEST(GraspBehaviour, AWaypointWhoseMeasurementCannotBeTakenIsRecordedAndTheConditionFollows) {
  Parts p(rimp::test::world());
  const Vec2 mu = p.tracker.belief(1)->mean;
  GraspBehaviour g(1);
  StepOutput out;
  tickAll(g, p.ctx, p.input({{1.0, 1.0}, M_PI / 2}), out);
  ASSERT_TRUE(out.plan_request);
  const rimp::plan::PlanResult plan = planBelow(mu, 2.5);
  const Vec2 w1 = plan.waypoints[1].position;
  g.onPlan(p.ctx, out.plan_request->request_id, plan);
  // A wall across the line of sight, 1 m ahead, seen by the scan.
  const Pose2 at{w1, M_PI / 2};
  StepInput in = p.input(at, 0, 0.1);
  in.scan = rimp::test::scanOf(at, {{at.position + Vec2(-1.5, 1.0), at.position + Vec2(1.5, 1.0)}});
  p.map.update(at, *in.scan, 0.1, p.tracker.beliefs());
  StepOutput o;
  tickAll(g, p.ctx, in, o);
  EXPECT_EQ(p.ctx.status.unmeasured_waypoints, 1);
  ASSERT_TRUE(o.plan_request) << "condition (i) follows: det Sigma is the prior's";
  EXPECT_EQ(o.plan_request->reason, PlanReason::Uncertainty);
}

// Issue 10, problem 7: the object is not where the prior says. From x*, half a metre from the
// prior mean, the camera sees nothing; today's filter throws that away and the next request
// carries the prior unchanged. The region in view is removed from the belief (negative
// information), so the planner plans on where the object can still be.
TEST(GraspBehaviour, NotSeeingTheObjectFromXStarMovesTheBeliefAndTheNextPlanUsesIt) {
  Parts p(rimp::test::world());
  const Vec2 mu = p.tracker.belief(1)->mean;
  const double det0 = p.tracker.belief(1)->covariance.determinant();
  GraspBehaviour g(1);
  StepOutput out;
  tickAll(g, p.ctx, p.input({{1.0, 1.0}, M_PI / 2}), out);  // 6 m away: the view holds none of it
  ASSERT_TRUE(out.plan_request);
  EXPECT_NEAR((out.plan_request->request.objects[0].mean - mu).norm(), 0.0, 1e-12);
  const auto at = graspPoint(p.ctx, 1, mu, Vec2(1.0, 1.0));
  ASSERT_TRUE(at);
  rimp::plan::PlanResult plan;
  plan.outcome = rimp::plan::PlanOutcome::found;
  rimp::plan::PlannedWaypoint w0, xs;
  w0.position = Vec2(1.0, 1.0);
  xs.position = *at;
  xs.is_grasp_point = true;
  w0.mu_offline = xs.mu_offline = mu;
  w0.det_sigma_offline = xs.det_sigma_offline = 1e-4;
  plan.waypoints = {w0, xs};
  g.onPlan(p.ctx, out.plan_request->request_id, plan);
  const Vec2 d = mu - *at;
  const Pose2 pose{*at, std::atan2(d.y(), d.x())};
  StepOutput o;
  tickAll(g, p.ctx, p.input(pose, 0, 0.1), o);
  ASSERT_TRUE(o.plan_request) << "at x*, not localized: a new plan";
  const auto& prior = o.plan_request->request.objects[0];
  ASSERT_EQ(prior.id, 1);
  EXPECT_GT((prior.mean - mu).norm(), 0.3) << "the request carries the prior unchanged";
  EXPECT_GT((prior.mean - *at).norm(), (mu - *at).norm()) << "the mean moves away from what was seen";
  EXPECT_TRUE(rimp::geometry::contains(p.k.workspace.boundary, prior.mean));
  EXPECT_GT(prior.covariance.determinant(), p.k.thresholds.eps) << "a miss never localizes";
  EXPECT_NE(prior.covariance.determinant(), det0);
  EXPECT_EQ(p.ctx.status.misses, 1);
}

}  // namespace

TEST(Disassemble, AStalledCarryBlamesAnObjectTheTaskPlacedOnlyWhenNoOtherIsNear) {
  // The carried body's centre at (3.0, 3.3): object 2 at a gap of 0.3 m, object 3 at 0.35 m.
  const Vec2 centre(3.0, 3.3), goal(8.05, 8.05);
  {
    Parts p(rimp::test::fixModeWorld("[3.0, 4.05]"));
    EXPECT_EQ(blockerOf(p.ctx, 1, goal, centre, true), 2) << "the nearest, nothing placed";
    p.tracker.setTaskRegion(2, "r1");
    EXPECT_EQ(blockerOf(p.ctx, 1, goal, centre, true), 3) << "2 stands where the task put it; 3 is near too";
    EXPECT_FALSE(blockerOf(p.ctx, 1, goal, centre, false)) << "no stall, nothing on the target";
  }
  {
    Parts p(rimp::test::fixModeWorld("[6.0, 3.0]"));  // 3 far away
    p.tracker.setTaskRegion(2, "r1");
    EXPECT_EQ(blockerOf(p.ctx, 1, goal, centre, true), 2) << "the only object near, settled or not";
  }
}

TEST(CarryRelease, AnObjectTheTaskPutOnTheTargetStaysAndTheReleaseGoesToAnotherSpotOfTheRegion) {
  Parts p(rimp::test::fixModeWorld("[6.0, 3.0]"));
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
  Parts p(rimp::test::fixModeWorld("[6.0, 3.0]"));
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

namespace {

// A scripted robot for one behaviour (no simulator): unicycle kinematics at dt, the gripper does
// what it is told, a grasp is done as soon as it is planned for (the robot is put in front of the
// object), except that plans for the objects in no_plan fail. held_still: no motion at all.
struct ScriptedRobot {
  ScriptedRobot(Parts& parts, const Pose2& start, int held_object) : p(parts), pose(start), held(held_object) {}
  Parts& p;
  Pose2 pose;
  int held{0};
  double t{0.0};
  std::vector<int> no_plan;
  bool held_still{false};
  std::vector<std::string> log;  // "grasp j", "release j", "no plan j", in order

  BehaviourState run(Behaviour& b, double until) {
    const double dt = 0.05, r = p.k.robot.radius;
    BehaviourState s = BehaviourState::Running;
    for (; t < until; t += dt) {
      p.tracker.update(pose, held, {});
      const StepInput in = p.input(pose, held, t);
      StepOutput out;
      s = b.tick(p.ctx, in, out);
      for (int guard = 0; s == BehaviourState::Again && guard < 8; ++guard) s = b.tick(p.ctx, in, out);
      if (s == BehaviourState::Succeeded || s == BehaviourState::Failed) return s;
      if (out.gripper) {
        b.onGripper(out.gripper->command_id, true, "");
        held = out.gripper->grasp ? out.gripper->object : 0;
        log.push_back((out.gripper->grasp ? "grasp " : "release ") + std::to_string(out.gripper->object));
      }
      if (out.plan_request) {
        const int j = out.plan_request->request.object_id;
        if (std::count(no_plan.begin(), no_plan.end(), j)) {
          rimp::plan::PlanResult none;
          none.outcome = rimp::plan::PlanOutcome::infeasible;
          none.reason = "test: no plan";
          b.onPlan(p.ctx, out.plan_request->request_id, none);
          log.push_back("no plan " + std::to_string(j));
        } else {
          const ObjectBeliefState& bj = *p.tracker.belief(j);
          pose.position = bj.mean - (r + bj.radius) * Vec2(std::cos(pose.psi), std::sin(pose.psi));
          held = j;
          log.push_back("grasp " + std::to_string(j));
        }
        continue;
      }
      if (held_still) continue;
      pose.position += out.v * dt * Vec2(std::cos(pose.psi), std::sin(pose.psi));
      pose.psi = rimp::geometry::wrapAngle(pose.psi + out.omega * dt);
    }
    return s;
  }
};

// Issue 10: Fix mode carried off object 2, which the task had released in r1, and then failed
// (object 1 could not be grasped again). The release failed at once and left object 2 at x**,
// outside r1: the task undone, and the failure report silent about it. The put-back it owed is
// carried out before the failure is reported, and the report says so.
TEST(CarryRelease, AFixModeThatFailsAfterMovingAPlacedObjectStillPutsItBack) {
  Parts p(rimp::test::fixModeWorld("[6.0, 3.0]"));  // object 3 far away: only object 2 can be blamed
  p.tracker.setTaskRegion(2, "r1");
  const Vec2 home = p.tracker.belief(2)->mean;
  // Object 1 carried (facing south) with its centre 0.25 m from object 2, then held still.
  ScriptedRobot robot{p, Pose2{{3.0, 3.7}, -M_PI / 2}, 1};
  CarryReleaseBehaviour b(1, p.k.region("r2")->centroid(), true);
  robot.held_still = true;
  robot.run(b, p.k.controller.stall_time + 1.0);
  ASSERT_EQ(p.ctx.status.fix_episodes, 1) << "the stall next to object 2 starts Fix mode";
  robot.held_still = false;
  robot.no_plan = {1};  // Fix mode cannot take object 1 again
  const BehaviourState s = robot.run(b, 2000.0);
  ASSERT_EQ(s, BehaviourState::Failed);
  const Vec2 now = p.tracker.belief(2)->mean;
  EXPECT_LE(rimp::geometry::signedDistance(p.k.region("r1")->polygon, now), 0.0)
      << "object 2 left at " << rimp::geometry::toString(now) << ", outside r1 where the task released it (at "
      << rimp::geometry::toString(home) << ")";
  // Fix mode did move object 2 (to x** and back), and did not get object 1 again.
  ASSERT_GE(std::count(robot.log.begin(), robot.log.end(), "grasp 2"), 2) << b.result().message;
  EXPECT_EQ(std::count(robot.log.begin(), robot.log.end(), "grasp 1"), 0);
  EXPECT_EQ(p.tracker.belief(2)->task_region, "r1");
  EXPECT_NE(b.result().message.find("Fix mode failed"), std::string::npos) << b.result().message;
  EXPECT_NE(b.result().message.find("object 2 put back at"), std::string::npos) << b.result().message;
}

}  // namespace

namespace {

// A guide whose route changes every `period` s (for the same goal): each new route is `longer`
// m longer than what remained, and the body gains `gain` m along it in between. as_new_leg: the
// change comes as a new leg (the ladder's or Fix mode's guide reset), else as a refresh.
class FlipFlopGuide final : public GlobalGuide {
 public:
  FlipFlopGuide(double period, double longer, double gain, bool as_new_leg)
      : period_(period), longer_(longer), gain_(gain), as_new_leg_(as_new_leg) {}
  const char* name() const override { return "flip-flop"; }
  GuideAnswer next(const GuideRequest& q) override {
    GuideAnswer a;
    a.target = q.goal;
    if (!started_) {
      started_ = true;
      a.new_leg = true;
      leg_start_ = q.now;
      remaining_at_leg_ = 100.0;
    } else if (q.now - leg_start_ >= period_) {
      remaining_at_leg_ = remaining(q.now) + longer_;
      leg_start_ = q.now;
      (as_new_leg_ ? a.new_leg : a.refreshed) = true;
    }
    a.remaining = remaining(q.now);
    return a;
  }
  void reset() override {}
  const std::vector<Vec2>& route() const override { return none_; }

 private:
  double remaining(double now) const { return remaining_at_leg_ - gain_ * std::min(1.0, (now - leg_start_) / period_); }
  double period_, longer_, gain_;
  bool as_new_leg_;
  bool started_{false};
  double leg_start_{0.0}, remaining_at_leg_{0.0};
  std::vector<Vec2> none_;
};

// First stall time of a body on that guide (infinity: none within `until`).
double firstStall(ExecutionContext& ctx, GlobalGuide& guide, double until) {
  ProgressChecker progress = ctx.makeProgressChecker();
  for (double t = 0.0; t < until; t += 0.05) {
    const GuideAnswer a = ctx.guide(guide, progress, {Vec2(1, 1), Vec2(8, 8), 0.3, 0.0, 0.25, 0, t});
    if (progress.check(a.remaining, t)) return t;
  }
  return std::numeric_limits<double>::infinity();
}

// Issue 10: every 8 s the route (or the leg) changes to one 3 m longer than what is left, and the
// body gains 1 m along each: it gets no nearer the goal, yet each change gave it a fresh start
// and it never stalled, looping until the time limit. It stalls once progress_reroutes fresh
// baselines have been spent without a gain on the best remaining distance.
TEST(ProgressChecker, RoutesThatKeepChangingWithoutGettingNearerEndInAStall) {
  Parts p(rimp::test::world());
  const double stall_time = p.k.controller.stall_time;
  const double bound = (p.params.progress_reroutes + 2) * 8.0 + stall_time;
  for (const bool as_new_leg : {false, true}) {
    ExecutionContext ctx(p.k, p.params, p.controller, p.tracker, p.map);
    FlipFlopGuide guide(8.0, 3.0, 1.0, as_new_leg);
    EXPECT_LT(firstStall(ctx, guide, 2000.0), bound) << (as_new_leg ? "new legs" : "new routes");
  }
}

// ...while a detour that pays off (one route 4 m longer, then steady gains) never stalls, and one
// that gains less than stall_progress per stall_time does.
TEST(ProgressChecker, ADetourThatGetsNearerDoesNotStall) {
  Parts p(rimp::test::world());
  FlipFlopGuide detour(5.0, 4.0, 5.0, false);  // every 5 s a route 4 m longer, 1 m/s along it
  EXPECT_EQ(firstStall(p.ctx, detour, 400.0), std::numeric_limits<double>::infinity());
  ProgressChecker c(0.05, 10.0, 1);
  c.reset(0.0, Vec2(8, 8));
  EXPECT_FALSE(c.check(5.0, 0.0));
  c.rebase(9.0);  // the one reroute: a fresh baseline, clock kept
  EXPECT_FALSE(c.check(8.9, 5.0));
  EXPECT_FALSE(c.check(8.0, 12.0));
  c.rebase(11.0);  // none left: 8.0 stands
  EXPECT_TRUE(c.check(10.9, 22.5));
  c.newLeg(12.0, 23.0);  // none left: no fresh clock either
  EXPECT_TRUE(c.check(12.0, 23.0));
  EXPECT_FALSE(c.check(4.9, 24.0)) << "a gain on the best restarts the clock";
  c.rebase(9.0);  // and makes the reroute free again
  EXPECT_FALSE(c.check(8.9, 30.0));
  // A goal that moves on the way (a grasp point chosen anew) is measured anew, no reroute spent.
  ProgressChecker m(0.05, 10.0, 0);
  m.reset(0.0, Vec2(8, 8));
  EXPECT_FALSE(m.check(5.0, 0.0));
  m.retarget(6.0, Vec2(8, 9));
  EXPECT_FALSE(m.check(5.9, 4.0));
  EXPECT_TRUE(m.check(5.9, 14.5)) << "the clock is kept";
  ASSERT_TRUE(m.goal());
  EXPECT_NEAR((*m.goal() - Vec2(8, 9)).norm(), 0.0, 1e-12);
}

}  // namespace
