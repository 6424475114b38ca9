// Restart safety of the executor (issue 11): the reconciliation of a symbolic action with the
// world that a restarted rimp-reactive runs before the action, and the control law's guard
// against a step without a scan (the first steps after a restart, a late sample in real time).
#include "context_parts.hpp"
#include "world.hpp"

#include "rimp/reactive/action_executor.hpp"
#include "rimp/reactive/behaviours/recovery.hpp"
#include "rimp/reactive/execution_context.hpp"
#include "rimp/reactive/reconcile.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace {

using rimp::geometry::Pose2;
using rimp::geometry::Vec2;
using namespace rimp::reactive;

Action grasp(int object) {
  Action a;
  a.id = 7;
  a.kind = ActionKind::Grasp;
  a.object = object;
  return a;
}

Action release(int object, const rimp::scenario::Knowledge& k, const std::string& region) {
  Action a;
  a.id = 8;
  a.kind = ActionKind::Release;
  a.object = object;
  a.region = region;
  a.target = k.region(region)->centroid();
  return a;
}

ObjectBeliefState belief(int id, const Vec2& mean, bool held, bool placed, bool localized = true) {
  ObjectBeliefState b;
  b.id = id;
  b.radius = 0.2;
  b.mean = mean;
  b.held = held;
  b.placed = placed;
  b.localized = localized;
  return b;
}

const Pose2 kPose{{3.0, 3.0}, 0.0};

TEST(Reconcile, AGraspOfTheHeldObjectIsDoneAndGoesOnToCarrying) {
  const auto k = rimp::test::world();
  const auto b = belief(1, {3.45, 3.0}, true, false);
  const auto r = reconcileAction(grasp(1), 1, kPose, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Done);
  EXPECT_TRUE(r.steps.empty());
  EXPECT_NE(r.why.find("already in the gripper"), std::string::npos) << r.why;
}

TEST(Reconcile, AGraspWithAnEmptyGripperRunsAsIs) {
  const auto k = rimp::test::world();
  const auto b = belief(1, {2.0, 7.0}, false, false, false);
  const auto r = reconcileAction(grasp(1), 0, kPose, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Run);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.steps[0].id, 7u);
  EXPECT_EQ(r.steps[0].kind, ActionKind::Grasp);
}

TEST(Reconcile, AGraspWhileHoldingAnotherObjectPutsThatOneDownAheadFirst) {
  const auto k = rimp::test::world();
  const auto b = belief(1, {2.0, 7.0}, false, false);
  const auto r = reconcileAction(grasp(1), 2, kPose, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Run);
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[0].kind, ActionKind::Release);
  EXPECT_EQ(r.steps[0].object, 2);
  // Just ahead of the body: robot radius 0.25 + object radius 0.2 along the heading.
  EXPECT_NEAR((r.steps[0].target - Vec2(3.45, 3.0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(r.steps[1].kind, ActionKind::Grasp);
  EXPECT_EQ(r.steps[1].object, 1);
}

TEST(Reconcile, AReleaseOfTheHeldObjectRunsAsIs) {
  const auto k = rimp::test::world();
  const auto b = belief(1, {3.45, 3.0}, true, false);
  const auto r = reconcileAction(release(1, k, "r1"), 1, kPose, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Run);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.steps[0].kind, ActionKind::Release);
  EXPECT_EQ(r.steps[0].id, 8u);
}

TEST(Reconcile, AReleaseWhoseObjectAlreadyStandsInTheTargetIsDone) {
  const auto k = rimp::test::world();
  // Placed inside r1 ([7.5, 9] x [1, 2.5]) but 0.6 m from its centroid: the region decides.
  const auto b = belief(1, {7.7, 1.2}, false, true);
  const auto r = reconcileAction(release(1, k, "r1"), 0, kPose, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Done);
  EXPECT_TRUE(r.steps.empty());
  EXPECT_NE(r.why.find("inside r1"), std::string::npos) << r.why;
}

TEST(Reconcile, AReleaseAppliedAfterTheLastSaveOfTheBeliefsIsDone) {
  // The gripper opened while the controller was down: the kept belief still says "held", at
  // the place it was last carried, which is in the target region.
  const auto k = rimp::test::world();
  const auto b = belief(1, {8.2, 1.8}, true, false);
  const auto r = reconcileAction(release(1, k, "r1"), 0, {{7.75, 1.8}, 0.0}, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Done);
}

TEST(Reconcile, AReleaseOfAnObjectNotInTheGripperAndElsewhereTakesItAgainItself) {
  const auto k = rimp::test::world();
  const auto b = belief(1, {4.0, 3.0}, false, true);  // put down out of the region (Fix mode)
  const auto r = reconcileAction(release(1, k, "r1"), 0, kPose, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Run);
  // One step, the release itself, told to take the object again: with the gripper still empty
  // it can clear the target first (a grasp run before it could not; see TakeAgain below).
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.steps[0].kind, ActionKind::Release);
  EXPECT_EQ(r.steps[0].region, "r1");
  EXPECT_TRUE(r.steps[0].take_again);
  EXPECT_FALSE(reconcileAction(release(1, k, "r1"), 1, kPose, &b, k).steps.at(0).take_again)
      << "a release of the held object runs as sent";
}

TEST(Reconcile, AReleaseWhileHoldingAnotherObjectPutsItDownThenTakesTheObjectAgain) {
  const auto k = rimp::test::world();
  // Even with object 1 in the region: the gripper holds object 2, so this is not a finished
  // release of 1 (Fix mode carrying a blocker when the controller died).
  const auto b = belief(1, {8.25, 1.75}, false, true);
  const auto r = reconcileAction(release(1, k, "r1"), 2, kPose, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Run);
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[0].kind, ActionKind::Release);
  EXPECT_EQ(r.steps[0].object, 2);
  EXPECT_FALSE(r.steps[0].take_again);
  EXPECT_TRUE(r.steps[0].set_aside) << "held for Fix mode: set aside clear of the release's way, not down here";
  EXPECT_TRUE(r.steps[0].region.empty());
  EXPECT_NEAR((r.steps[0].target - k.region("r1")->centroid()).norm(), 0.0, 1e-12);
  EXPECT_EQ(r.steps[1].kind, ActionKind::Release);
  EXPECT_EQ(r.steps[1].object, 1);
  EXPECT_TRUE(r.steps[1].take_again);
}

TEST(Reconcile, APriorMeanInTheTargetIsNotEvidenceOfARelease) {
  // Nothing kept of object 1 but its prior (never seen, never carried): its mean lying in the
  // region does not say the object is there.
  const auto k = rimp::test::world();
  const auto b = belief(1, {8.25, 1.75}, false, false, false);
  const auto r = reconcileAction(release(1, k, "r1"), 0, kPose, &b, k);
  EXPECT_EQ(r.verdict, Reconciliation::Verdict::Run);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_TRUE(r.steps[0].take_again);
  const auto none = reconcileAction(release(1, k, "r1"), 0, kPose, nullptr, k);
  EXPECT_EQ(none.verdict, Reconciliation::Verdict::Run);
  ASSERT_EQ(none.steps.size(), 1u);
  EXPECT_TRUE(none.steps[0].take_again);
}

// --- a release taken up again with its object set down (TakeAgainBehaviour) -----------------

// The first step of a restarted ReleaseObject(1, region) sent with take_again, object `held` in
// the gripper, from (4, 4) in fixModeWorld (set `ex` up before: beliefs, task releases).
StepOutput firstTakeAgainStep(ActionExecutor& ex, const rimp::scenario::Knowledge& k, const std::string& region,
                              int held = 0) {
  const Pose2 start{{4.0, 4.0}, 0.0};
  Action a = release(1, k, region);
  a.take_again = true;
  ex.step(rimp::test::inputAt(start, held, 0.0));
  ex.startAction(a);
  return ex.step(rimp::test::inputAt(start, held, 0.05));
}

// rimp-reactive killed inside Fix mode, after setting object 1 down and before moving the
// object that stands on the target: the restarted release moves that object first, while the
// gripper is empty, and only then grasps 1 (chaos.sh, rotation, rimp-reactive killed at
// t = 67 s: grasping 1 first gave a grasp and a release the undisturbed run does not make).
// In fixModeWorld object 2 stands on r1's centroid, the release target.
TEST(TakeAgain, AnObjectOnTheTargetIsMovedBeforeTheObjectIsGraspedAgain) {
  const auto k = rimp::test::fixModeWorld("[6.0, 3.0]");
  ActionExecutor ex(k);
  const StepOutput out = firstTakeAgainStep(ex, k, "r1");
  ASSERT_TRUE(out.plan_request);
  EXPECT_EQ(out.plan_request->request.object_id, 2) << "the blocker first";
  EXPECT_EQ(out.plan_request->reason, PlanReason::FixMode);
  EXPECT_EQ(ex.status().fix_episodes, 1);
}

// The occupant's belief counts by its mean even when it is not localized (a prior never
// measured: rotation's blocker in the chaos run killed at t = 162 s), except for one the robot
// set down whose belief is not localized: a release applied while the controller was down
// (restoreBeliefs widened it), so the object may stand elsewhere.
TEST(TakeAgain, AnUnmeasuredOccupantCountsAndAnUnseenSetDownDoesNot) {
  for (const bool unseen_release : {false, true}) {
    const auto k = rimp::test::fixModeWorld("[6.0, 3.0]");
    ActionExecutor ex(k);
    auto kept = ex.beliefs();
    for (auto& b : kept)
      if (b.id == 2) {
        b.covariance = Eigen::Matrix2d::Identity() * 0.04;  // det 1.6e-3: not localized
        b.localized = false;
        b.held = unseen_release;
        b.placed = unseen_release;
      }
    ex.restoreBeliefs(kept, unseen_release ? 0.2 : 0.0);
    const StepOutput out = firstTakeAgainStep(ex, k, "r1");
    ASSERT_TRUE(out.plan_request) << (unseen_release ? "unseen release" : "unmeasured");
    EXPECT_EQ(out.plan_request->request.object_id, unseen_release ? 1 : 2)
        << (unseen_release ? "an unseen set-down is settled by readings on the way" : "the blocker first");
  }
}

TEST(TakeAgain, WithTheTargetFreeOrItsOccupantPlacedByTheTaskTheObjectIsGraspedFirst) {
  for (const bool placed : {false, true}) {
    // Free: r2 has nothing on it. Placed: object 2 stands in r1 where the task put it; the
    // release decides about it once object 1 is carried there (another spot, or Blocked).
    const auto k = rimp::test::fixModeWorld("[6.0, 3.0]");
    ActionExecutor ex(k);
    if (placed) ex.recordTaskRelease(2, "r1");
    const StepOutput out = firstTakeAgainStep(ex, k, placed ? "r1" : "r2");
    ASSERT_TRUE(out.plan_request) << (placed ? "placed" : "free");
    EXPECT_EQ(out.plan_request->request.object_id, 1) << (placed ? "placed" : "free");
    EXPECT_EQ(ex.status().fix_episodes, 0);
  }
}

// Killed while Fix mode carried the blocker 2 away from r1: the restarted controller takes 2
// on to x** (clear of the way to r1), where the plain set-down would release it at once where
// the robot stands, next to the target it blocked.
TEST(SetAside, AHeldBlockerIsCarriedToXStarStarClearOfTheRelease) {
  const auto k = rimp::test::fixModeWorld("[6.0, 3.0]");
  const Vec2 goal = k.region("r1")->centroid();
  const Pose2 near{{3.0, 3.3}, -M_PI / 2};  // holding 2, just off the target
  auto kept = ActionExecutor(k).beliefs();
  for (auto& b : kept)
    if (b.id == 2) b = belief(2, near.position + Vec2(0.0, -0.45), true, false);
  ActionExecutor ex(k);
  ex.restoreBeliefs(kept);
  ex.step(rimp::test::inputAt(near, 2, 0.0));
  Action aside;
  aside.id = 5;
  aside.kind = ActionKind::Release;
  aside.object = 2;
  aside.target = goal;
  aside.set_aside = true;
  ex.startAction(aside);
  const StepOutput out = ex.step(rimp::test::inputAt(near, 2, 0.05));
  EXPECT_FALSE(out.gripper) << "not released where it stands";
  const auto& phase = ex.status().phase;
  ASSERT_NE(phase.find("carry 2 to "), std::string::npos) << phase;
  // The x** of the phase is well away from the target it blocked.
  double x = 0.0, y = 0.0;
  ASSERT_EQ(std::sscanf(phase.c_str() + phase.find('(') + 1, "%lf, %lf", &x, &y), 2) << phase;
  EXPECT_GT((Vec2(x, y) - goal).norm(), 1.0) << phase;
}

TEST(TakeAgain, WithTheObjectAlreadyInTheGripperTheReleaseGoesOnAtOnce) {
  const auto k = rimp::test::fixModeWorld("[6.0, 3.0]");
  ActionExecutor ex(k);
  const StepOutput out = firstTakeAgainStep(ex, k, "r2", 1);
  EXPECT_FALSE(out.plan_request) << "no grasp: object 1 is held";
  EXPECT_FALSE(out.outcome);
  EXPECT_NE(ex.status().phase.find("carry 1"), std::string::npos) << ex.status().phase;
}

// --- the put-backs Fix mode owes --------------------------------------------------------------

// A rimp-reactive restarted while it owes a put-back (its state file: the beliefs and the
// put-backs) puts the object back, with the re-sent release or alone when the release is found
// done. Object 2 was put in r1 by the task; object 1, carried to r2, stalls next to it, so Fix
// mode moves 2 and owes putting it back at (3.0, 2.6) once 1 is released.
TEST(Restart, ThePutBacksFixModeOwesAreKeptAcrossARestart) {
  const auto k = rimp::test::fixModeWorld("[6.0, 3.0]");
  const Vec2 home(3.0, 2.6);
  // The carried body's centre 0.15 m from object 2, the robot held in place (a stall).
  const Pose2 stuck{{3.0, 3.6}, -M_PI / 2};
  ActionExecutor before(k);
  before.recordTaskRelease(2, "r1");
  before.step(rimp::test::inputAt(stuck, 1, 0.0));
  before.startAction(release(1, k, "r2"));
  double t = 0.0;
  for (int i = 0; i < 600 && before.putBacks().empty(); ++i) before.step(rimp::test::inputAt(stuck, 1, t += 0.05));
  const auto owed = before.putBacks();
  ASSERT_EQ(owed.size(), 1u) << "Fix mode took object 2 after " << t << " s";
  EXPECT_EQ(owed[0].first, 2);
  EXPECT_NEAR((owed[0].second - home).norm(), 0.0, 1e-9);

  // Killed once Fix mode had carried 2 to x**: what the state file keeps.
  std::vector<ObjectBeliefState> kept = before.beliefs();
  for (auto& b : kept)
    if (b.id == 2) b = belief(2, {1.0, 4.5}, false, true);
  for (auto& b : kept)
    if (b.id == 2) b.task_region = "r1";
  {
    // The release is sent again with 1 in the gripper: it takes the put-back on.
    ActionExecutor after(k);
    after.restoreBeliefs(kept);
    after.restorePutBacks(owed);
    EXPECT_EQ(after.putBacks(), owed);
    after.step(rimp::test::inputAt(stuck, 1, 0.0));
    after.startAction(release(1, k, "r2"));
    after.step(rimp::test::inputAt(stuck, 1, 0.05));
    EXPECT_EQ(after.putBacks(), owed) << "the release puts 2 back once it is done";
  }
  // Object 1 stands in r2 (the release was done): the put-back runs alone, and a grasp that
  // comes first does it before its own grasp.
  for (auto& b : kept)
    if (b.id == 1) b = belief(1, k.region("r2")->centroid(), false, true);
  const Pose2 there{{7.0, 7.0}, 0.0};
  for (const bool alone : {true, false}) {
    ActionExecutor after(k);
    after.restoreBeliefs(kept);
    after.restorePutBacks(owed);
    after.step(rimp::test::inputAt(there, 0, 0.0));
    if (alone) after.startPutBacks(9, 1);
    else after.startAction(grasp(1));
    const StepOutput out = after.step(rimp::test::inputAt(there, 0, 0.05));
    ASSERT_TRUE(out.plan_request) << (alone ? "put-backs alone" : "grasp");
    EXPECT_EQ(out.plan_request->request.object_id, 2) << "the grasp of the put-back";
    EXPECT_EQ(out.plan_request->reason, PlanReason::FixMode);
    EXPECT_TRUE(after.putBacks().size() == 1u && after.putBacks()[0].first == 2);
  }
  // Saved just as the put-back released 2 at its place: nothing is owed.
  for (auto& b : kept)
    if (b.id == 2) b.mean = home + Vec2(0.03, 0.0);
  ActionExecutor after(k);
  after.restoreBeliefs(kept);
  after.restorePutBacks(owed);
  EXPECT_TRUE(after.putBacks().empty());
}

// --- the control law without a scan ---------------------------------------------------------

using Parts = rimp::test::ContextParts;

TEST(LawStep, WithoutAScanTheRobotStandsStillAndNothingIsJudgedBlocked) {
  Parts p(rimp::test::world());
  StepInput in;
  in.pose = {{3.0, 3.0}, 0.0};
  in.scan = rimp::test::scanOf(in.pose, {});
  StepOutput out;
  const Command seen = p.ctx.lawStep(in, out, Vec2(4.0, 3.0), DriveMode::kForward);
  ASSERT_EQ(seen.status, CommandStatus::kMoving);
  ASSERT_GT(out.v, 0.0);  // with a scan the law drives towards the target
  in.scan.reset();        // the next step's scan has not come
  out = StepOutput{};
  out.v = out.omega = 1.0;
  const Command blind = p.ctx.lawStep(in, out, Vec2(4.0, 3.0), DriveMode::kForward);
  EXPECT_EQ(out.v, 0.0);
  EXPECT_EQ(out.omega, 0.0);
  EXPECT_EQ(blind.status, CommandStatus::kMoving);
  EXPECT_EQ(blind.v, 0.0);
  ProgressChecker progress = p.ctx.makeProgressChecker();
  EXPECT_FALSE(p.ctx.drive(in, out, Vec2(4.0, 3.0), std::nullopt, 1.0, progress));
  EXPECT_EQ(out.v, 0.0);
}

TEST(LawStep, ABackUpWithoutAScanHoldsStillAndGoesOnOnceScansReturn) {
  Parts p(rimp::test::world());
  BackUp b;
  StepInput in;
  in.pose = {{3.0, 3.0}, 0.0};
  in.scan = rimp::test::scanOf(in.pose, {{Vec2(3.28, 2.0), Vec2(3.28, 4.0)}});  // 3 cm ahead
  ASSERT_TRUE(b.startIfPressed(p.ctx, in));
  in.scan.reset();
  StepOutput out;
  out.v = -1.0;
  EXPECT_EQ(b.step(p.ctx, in, out), BackUp::State::Running);
  EXPECT_EQ(out.v, 0.0);
  in.scan = rimp::test::scanOf(in.pose, {{Vec2(3.28, 2.0), Vec2(3.28, 4.0)}});
  EXPECT_EQ(b.step(p.ctx, in, out), BackUp::State::Running);
  EXPECT_LT(out.v, 0.0);
}

}  // namespace
