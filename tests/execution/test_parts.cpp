// The executor's parts alone: belief tracker, sensed map, progress checker, replan monitor, guides.
#include "world.hpp"

#include "rimp/reactive/belief_tracker.hpp"
#include "rimp/reactive/controller.hpp"
#include "rimp/reactive/execution_context.hpp"
#include "rimp/reactive/guide.hpp"
#include "rimp/reactive/progress_checker.hpp"
#include "rimp/reactive/replan_monitor.hpp"
#include "rimp/reactive/sensed_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>

namespace {

using rimp::geometry::Pose2;
using rimp::geometry::Vec2;
using namespace rimp::reactive;

TEST(BeliefTracker, AReadingPullsTheMeanAndShrinksTheCovariance) {
  const auto k = rimp::test::world();
  BeliefTracker t(k, 1e-6);
  const double det0 = t.belief(1)->covariance.determinant();
  CameraReading c;
  c.object_id = 1;
  c.y = Vec2(1.0, 0.0);  // 1 m ahead of a robot at (2, 6) facing +y: the object at (2, 7)... rotated
  c.R = Eigen::Matrix2d::Identity() * 0.01;
  EXPECT_TRUE(t.update(Pose2{{1.0, 7.5}, 0.0}, 0, {c}));  // world reading (2, 7.5)
  EXPECT_LT(t.belief(1)->covariance.determinant(), det0);
  EXPECT_GT(t.belief(1)->mean.y(), 7.3);
  EXPECT_FALSE(t.update(Pose2{{1.0, 7.5}, 0.0}, 0, {}));  // nothing new
}

// A restarted rimp-reactive whose state file says "held" while the gripper is empty: the release
// came after the last save, somewhere within held_drift of the kept mean. The widened belief lets
// the first reading move the mean to the object (chaos.sh, rotation, rimp-reactive killed as the
// simulator applied a Fix-mode release: the grasp at the stale mean was refused five times).
TEST(BeliefTracker, ARestoredHeldBeliefIsWidenedByTheDriftSinceItWasSaved) {
  const auto k = rimp::test::world();
  const Vec2 kept(4.0, 3.0), truth(4.2, 3.0);
  for (const double drift : {0.0, 0.22}) {
    BeliefTracker t(k, 1e-6);
    ObjectBeliefState b = *t.belief(1);
    b.mean = kept;
    b.covariance = Eigen::Matrix2d::Identity() * 1e-6;
    b.held = true;
    b.localized = true;
    t.restoreBeliefs({b}, drift);
    const Pose2 pose{{3.0, 3.0}, 0.0};
    CameraReading r;
    r.object_id = 1;
    r.y = truth - pose.position;  // psi = 0: robot frame = world frame
    r.R = Eigen::Matrix2d::Identity() * 1e-3;
    t.update(pose, 0, {r});  // gripper empty: released since the save
    const auto& after = *t.belief(1);
    EXPECT_FALSE(after.held);
    EXPECT_TRUE(after.placed);
    if (drift == 0.0) {
      EXPECT_LT((after.mean - kept).norm(), 0.01) << "the pinned covariance ignores the reading";
    } else {
      EXPECT_LT((after.mean - truth).norm(), 0.01) << "the widened belief follows the reading";
    }
  }
}

TEST(BeliefTracker, TheHeldObjectRidesInTheGripperAndIsRememberedWhereReleased) {
  const auto k = rimp::test::world();
  BeliefTracker t(k, 1e-6);
  EXPECT_TRUE(t.update(Pose2{{3.0, 3.0}, M_PI / 2}, 1, {}));
  EXPECT_TRUE(t.belief(1)->held);
  EXPECT_NEAR((t.belief(1)->mean - Vec2(3.0, 3.45)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(t.belief(1)->covariance(0, 0), 1e-6, 1e-18);
  EXPECT_TRUE(t.update(Pose2{{3.0, 3.0}, M_PI / 2}, 0, {}));
  EXPECT_FALSE(t.belief(1)->held);
  EXPECT_TRUE(t.belief(1)->placed);
  auto saved = t.beliefs();
  BeliefTracker fresh(k, 1e-6);
  fresh.restoreBeliefs(saved);
  EXPECT_TRUE(fresh.belief(1)->placed);
  EXPECT_NEAR((fresh.belief(1)->mean - Vec2(3.0, 3.45)).norm(), 0.0, 1e-12);
}

// Negative information: the camera at (2, 4.5) facing the prior mean (2, 7), range 3 m, sees
// nothing (a disk view: what lies within 3 m of the robot).
std::function<bool(const Vec2&)> discView(const Vec2& at, double range) {
  return [at, range](const Vec2& p) { return (p - at).norm() <= range; };
}

TEST(BeliefTracker, AMissRemovesTheRegionSeenOncePerViewpoint) {
  const auto k = rimp::test::world();
  BeliefTracker t(k, 1e-6);
  const Vec2 mu0 = t.belief(1)->mean;
  const Pose2 view{{2.0, 4.5}, M_PI / 2};
  const auto r = t.missed(view, 1, discView(view.position, 3.0));
  ASSERT_TRUE(r.applied) << r.why;
  EXPECT_GT(r.seen_mass, 0.2);
  EXPECT_GT(t.belief(1)->mean.y(), mu0.y() + 0.2) << "the mean leaves the region seen";
  EXPECT_FALSE(t.belief(1)->localized);
  // The same viewpoint again (a step later, a little turned): not counted twice.
  const auto again = t.missed({{2.05, 4.5}, 1.4}, 1, discView({2.05, 4.5}, 3.0));
  EXPECT_FALSE(again.applied);
  EXPECT_NE(again.why.find("counted"), std::string::npos) << again.why;
  // Another viewpoint is.
  EXPECT_TRUE(t.missed({{3.5, 6.0}, 0.0}, 1, discView({3.5, 6.0}, 3.0)).applied);
}

TEST(BeliefTracker, AMissNeverLocalizesAndKeepsTheMeanInFreeSpace) {
  const auto k = rimp::test::world("thresholds: {eps: 0.05}\n");
  BeliefTracker t(k, 1e-6);
  // A view of everything but a strip west of x = 0.5: what is left is narrow (det below eps),
  // and the workspace ends at x = 0.
  FreeSpace space;
  space.boundary = k.workspace.boundary;
  for (const auto& w : k.workspace.known) space.obstacles.push_back(w.vertices);
  const auto r = t.missed({{2.0, 7.0}, 0.0}, 1, [](const Vec2& p) { return p.x() > 0.5; }, space);
  ASSERT_TRUE(r.applied) << r.why;
  EXPECT_LT(t.belief(1)->mean.x(), 0.5);
  EXPECT_GT(t.belief(1)->covariance.determinant(), k.thresholds.eps) << "only a reading localizes";
  EXPECT_FALSE(t.belief(1)->localized);
  EXPECT_TRUE(space.contains(t.belief(1)->mean));
  // A mean inside the known wall (x 5..5.4, y 0..6) is moved out to where the object fits.
  const Vec2 out = space.nearestFree(Vec2(5.1, 3.0), 0.2);
  EXPECT_TRUE(space.contains(out));
  EXPECT_NEAR(out.x(), 4.8, 1e-9);
}

// Issue 10 (clutter-hard): a view does not see into the object standing beside the belief's
// mean, so after the miss all that is left lies inside that object, and the mean went there:
// no lattice cell had a line of sight to it, and every plan was infeasible. An object cannot
// stand where another one stands: those disks are taken, and the mean stays out of them.
TEST(BeliefTracker, AMissNeverLeavesTheMeanInsideAnotherObject) {
  const auto k = rimp::test::world();
  const Vec2 other(2.6, 7.0);  // an object of radius 0.2, 0.6 m east of the prior mean (2, 7)
  const auto view = [other](const Vec2& p) { return (p - other).norm() > 0.45; };
  FreeSpace walls;
  walls.boundary = k.workspace.boundary;
  for (const auto& w : k.workspace.known) walls.obstacles.push_back(w.vertices);
  BeliefTracker without(k, 1e-6);
  ASSERT_TRUE(without.missed({{2.0, 4.5}, M_PI / 2}, 1, view, walls).applied);
  EXPECT_LT((without.belief(1)->mean - other).norm(), 0.4) << "the control: walls alone leave it inside";
  FreeSpace space = walls;
  space.taken.push_back({other, 0.2 + 0.2});
  BeliefTracker t(k, 1e-6);
  const auto r = t.missed({{2.0, 4.5}, M_PI / 2}, 1, view, space);
  ASSERT_TRUE(r.applied) << r.why;
  EXPECT_GE((t.belief(1)->mean - other).norm(), 0.4) << rimp::geometry::toString(t.belief(1)->mean);
  EXPECT_TRUE(space.contains(t.belief(1)->mean));
  EXPECT_FALSE(t.belief(1)->localized);
}

TEST(BeliefTracker, AMissOfAViewThatHeldAllOfTheBeliefWidensItAndTheSwitchTurnsItOff) {
  const auto k = rimp::test::world();
  BeliefTracker t(k, 1e-6);
  const double det0 = t.belief(1)->covariance.determinant();
  const auto r = t.missed({{2.0, 6.5}, 0.0}, 1, discView({2.0, 6.5}, 3.0));  // 0.5 m from the mean
  ASSERT_TRUE(r.applied) << r.why;
  EXPECT_GE(r.widenings, 1);
  EXPECT_GT(t.belief(1)->covariance.determinant(), det0) << "the search widens";
  MissPolicy off;
  off.enabled = false;
  BeliefTracker u(k, 1e-6, off);
  EXPECT_FALSE(u.missed({{2.0, 6.5}, 0.0}, 1, discView({2.0, 6.5}, 3.0)).applied);
  EXPECT_EQ(u.belief(1)->mean, Vec2(2.0, 7.0));
  // Never a localized object (2: det 1e-8), never the held one.
  EXPECT_FALSE(t.missed({{7.0, 1.75}, 0.0}, 2, discView({7.0, 1.75}, 3.0)).applied);
  t.update({{3.0, 3.0}, 0.0}, 1, {});
  EXPECT_FALSE(t.missed({{3.0, 5.0}, 0.0}, 1, discView({3.0, 5.0}, 3.0)).applied);
}

TEST(BeliefTracker, ViewsOverTheMiddleOfTheBeliefLeaveItCentredWhereNoViewLooked) {
  // Four viewpoints on the way in towards the prior mean (2, 7), each seeing 1.5 m around it,
  // see nothing: what is left is a ring around what they saw. Its moment-matched mean lies in
  // the ring's hole, where a plan would look again and a request from there repeat itself; the
  // belief is centred on the most probable point left instead, outside every view.
  const auto k = rimp::test::world();
  BeliefTracker t(k, 1e-6);
  FreeSpace space;
  space.boundary = k.workspace.boundary;
  const std::vector<Vec2> views = {{0.9, 5.9}, {1.3, 6.3}, {1.66, 6.66}, {2.2, 7.19}};
  MissResult last;
  for (const auto& v : views) {
    const MissResult r = t.missed({v, M_PI / 4}, 1, discView(v, 1.5), space);
    if (r.applied) last = r;
  }
  ASSERT_TRUE(last.applied) << last.why;
  for (const auto& v : views)
    EXPECT_GT((t.belief(1)->mean - v).norm(), 1.5) << "the mean lies in the view from " << v.transpose();
  EXPECT_TRUE(last.at_mode);
  EXPECT_FALSE(t.belief(1)->localized);
  EXPECT_GT(t.belief(1)->covariance.determinant(), k.thresholds.eps) << "the search goes on around it";
}

struct MapFixture : ::testing::Test {
  rimp::scenario::Knowledge k = rimp::test::world();
  ExecutorParams params;
  BeliefTracker tracker{k, 1e-6};
  SensedMap map{k, params};
};

TEST_F(MapFixture, ReturnsOnUnknownObstaclesAreStoredThoseOnKnownThingsAreNot) {
  const Pose2 pose{{4.0, 3.0}, 0.0};
  // A face 1 m west (unknown) and the known wall's west face 1 m east.
  const auto scan = rimp::test::scanOf(pose, {{Vec2(3.0, 2.5), Vec2(3.0, 3.5)}, {Vec2(5.0, 0.5), Vec2(5.0, 5.5)}});
  EXPECT_TRUE(map.update(pose, scan, 1.0, tracker.beliefs()));
  EXPECT_GT(map.size(), 0u);
  EXPECT_FALSE(map.freeForDisk(Vec2(3.0, 3.0), 0.25, 0, tracker.beliefs()));
  EXPECT_TRUE(map.freeForDisk(Vec2(4.0, 3.0), 0.25, 0, tracker.beliefs()));
  EXPECT_FALSE(map.freeForDisk(Vec2(5.2, 3.0), 0.25, 0, tracker.beliefs())) << "the known wall";
  for (const auto& c : map.clusters(tracker.beliefs()))
    for (const auto& p : c.points) EXPECT_LT(p.x(), 4.0) << "only the unknown face is a cluster";
  // Condition (iii) sees what was sensed after the plan, not before.
  EXPECT_TRUE(map.nearSensedSince(Vec2(3.1, 3.0), 0.25, 0.5, tracker.beliefs()));
  EXPECT_FALSE(map.nearSensedSince(Vec2(3.1, 3.0), 0.25, 1.5, tracker.beliefs()));
}

// Issue 10 (the bar's rotation-hard 171): returns on an object recorded while its belief was
// still elsewhere are explained by the belief once it converges, but once the object is held
// its belief rides in the gripper and they stand where it was taken from, behind the carried
// pair and outside the field of view where no ray carves them: the safety filter stopped the
// robot there for good. The executor forgets them at the grasp (SensedMap::forgetAround).
TEST_F(MapFixture, ReturnsOnAGraspedObjectWhereItStoodAreForgotten) {
  const Pose2 pose{{2.0, 5.0}, M_PI / 2};
  // The face of object 1 (radius 0.2) standing at (2, 6.2), while its belief is at (2, 7).
  const auto scan = rimp::test::scanOf(pose, {{Vec2(1.85, 6.0), Vec2(2.15, 6.0)}});
  auto beliefs = tracker.beliefs();
  map.update(pose, scan, 1.0, beliefs);
  ASSERT_GT(map.size(), 0u);
  for (auto& b : beliefs)
    if (b.id == 1) b.mean = Vec2(2.0, 6.2);  // converged on the object
  // A disk reaching 5 cm past the face, the object itself not counted (ignore_object).
  EXPECT_TRUE(map.freeForDisk(Vec2(2.0, 5.8), 0.25, 1, beliefs)) << "explained by the object";
  for (auto& b : beliefs)
    if (b.id == 1) {
      b.held = true;
      b.mean = Vec2(3.0, 5.0);  // carried away
    }
  EXPECT_FALSE(map.freeForDisk(Vec2(2.0, 5.8), 0.25, 1, beliefs)) << "the stale face stands where it was";
  EXPECT_TRUE(map.forgetAround(Vec2(2.0, 6.2), 0.2 + params.free_object_margin));
  EXPECT_EQ(map.size(), 0u);
  EXPECT_TRUE(map.freeForDisk(Vec2(2.0, 5.8), 0.25, 1, beliefs));
}

TEST_F(MapFixture, AReturnThatLaterRaysPassBeyondIsCarved) {
  const Pose2 pose{{2.0, 2.0}, 0.0};
  EXPECT_TRUE(map.update(pose, rimp::test::scanOf(pose, {{Vec2(3.0, 1.7), Vec2(3.0, 2.3)}}), 0.0, tracker.beliefs()));
  EXPECT_GT(map.size(), 0u);
  EXPECT_TRUE(map.update(pose, rimp::test::scanOf(pose, {}), 1.0, tracker.beliefs()));
  EXPECT_EQ(map.size(), 0u);
}

TEST_F(MapFixture, ThePlanningMapNeverPutsTheRobotInCollision) {
  const Pose2 pose{{2.0, 2.0}, 0.0};
  // A face 2 cm from the body: a hull would reach the disk, so it becomes small disks.
  map.update(pose, rimp::test::scanOf(pose, {{Vec2(2.27, 1.5), Vec2(2.27, 2.5)}}), 0.0, tracker.beliefs());
  const auto m = map.planningMap(1, tracker.beliefs(), pose.position);
  bool near_face = false;
  for (const auto& poly : m.polygons) EXPECT_GT(rimp::geometry::signedDistance(poly, pose.position), 0.25);
  for (const auto& d : m.disks) {
    EXPECT_GT((d.center - pose.position).norm(), 0.25 + d.radius);
    near_face = near_face || (d.center - Vec2(2.27, 2.0)).norm() < 0.6;
  }
  EXPECT_TRUE(near_face);
}

TEST_F(MapFixture, TheCorridorSearchGoesAroundTheKnownWall) {
  const auto r = map.search(Vec2(3.0, 1.0), 0.3, 0, tracker.beliefs(), Vec2(7.0, 1.0));
  ASSERT_TRUE(r.reached_goal);
  double top = 0.0;
  for (const auto& p : r.path()) top = std::max(top, p.y());
  EXPECT_GT(top, 6.0) << "the wall ends at y = 6";
  EXPECT_GT(r.distanceAt(Vec2(7.0, 1.0)), 10.0);
}

TEST(ProgressChecker, StallsOnlyAfterTheTimeWithoutProgress) {
  ProgressChecker p(0.05, 10.0);
  p.reset(0.0);
  EXPECT_FALSE(p.check(5.0, 0.0));
  EXPECT_FALSE(p.check(4.98, 9.0));  // less than 5 cm: no progress
  EXPECT_TRUE(p.check(4.97, 10.5));
  EXPECT_FALSE(p.check(4.0, 11.0));  // progress restarts the clock
  EXPECT_FALSE(p.check(4.0, 20.0));
  p.rebase(6.0);                     // a longer route: measured anew, clock kept
  EXPECT_TRUE(p.check(5.99, 21.5));
  p.reset(22.0);
  EXPECT_FALSE(p.check(5.99, 30.0));
}

// The stall's evidence names its cause: a skipped waypoint was logged "no progress for 10 s"
// when the law had stopped for law_stop_time (1 s).
TEST(ProgressChecker, TheStallNamesItsCause) {
  ProgressChecker p(0.05, 10.0, 0, 1.0);
  p.reset(0.0);
  EXPECT_FALSE(p.lawStopped(true, 2.0));
  EXPECT_TRUE(p.lawStopped(true, 3.2));
  EXPECT_EQ(p.stallCause(3.2), "the control law stopped for 1.2 s");
  EXPECT_FALSE(p.lawStopped(false, 3.3));
  p.check(5.0, 4.0);
  EXPECT_TRUE(p.check(5.0, 14.5));
  EXPECT_EQ(p.stallCause(14.5), "no progress for 10 s");
}

TEST(ReplanMonitor, EachConditionFiresWithItsValuesAndThresholds) {
  rimp::scenario::Thresholds th;
  th.eps_mu = 0.3;
  th.eps_sigma = 1e-3;
  ReplanMonitor m(th);
  ObjectBeliefState b;
  b.id = 1;
  b.mean = Vec2(2.0, 7.0);
  b.covariance = Eigen::Matrix2d::Identity() * 0.01;  // det 1e-4
  rimp::plan::PlannedWaypoint w;
  w.mu_offline = Vec2(2.0, 7.0);
  w.det_sigma_offline = 1e-4;
  auto none = [](const Vec2&) { return false; };
  auto inside = [](const Vec2&) { return true; };
  EXPECT_FALSE(m.atWaypoint(1, b, w, Vec2(1, 1), true, none));
  // (iii) only towards a waypoint, not x*.
  auto f = m.atWaypoint(1, b, w, Vec2(1, 1), true, inside);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->reason, PlanReason::WaypointInObstacle);
  EXPECT_FALSE(m.atWaypoint(1, b, w, Vec2(1, 1), false, inside));
  // (i)
  b.covariance = Eigen::Matrix2d::Identity() * 0.1;  // det 1e-2 > 1e-4 + 1e-3
  f = m.atWaypoint(1, b, w, Vec2(1, 1), true, inside);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->reason, PlanReason::Uncertainty);
  EXPECT_NEAR(f->value, 1e-2, 1e-12);
  EXPECT_NEAR(f->threshold, 1.1e-3, 1e-12);
  EXPECT_NE(f->message.find("(i)"), std::string::npos);
  // (ii) is the cause of both when the mean left the plan's.
  b.mean = Vec2(2.5, 7.0);
  f = m.atWaypoint(1, b, w, Vec2(1, 1), true, inside);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->reason, PlanReason::MeanDeviation);
  EXPECT_NEAR(f->value, 0.5, 1e-12);
  EXPECT_NEAR(f->threshold, 0.3, 1e-12);
  // At x*, and after skipping.
  EXPECT_TRUE(m.atGraspPoint(b));
  b.covariance = Eigen::Matrix2d::Identity() * 1e-3;
  EXPECT_FALSE(m.atGraspPoint(b));
  EXPECT_FALSE(m.afterSkipping(3, 3, 10.0));
  ASSERT_TRUE(m.afterSkipping(4, 3, 10.0));
  EXPECT_EQ(m.afterSkipping(4, 3, 10.0)->reason, PlanReason::Stalled);
}

TEST(Guide, NoneSendsTheLawToTheGoal) {
  NoGuide g;
  GuideRequest q{Vec2(0, 0), Vec2(3, 4), 0.3, 0.0, 0.25, 0, 0.0};
  auto a = g.next(q);
  EXPECT_TRUE(a.new_leg);
  EXPECT_EQ(a.target, Vec2(3, 4));
  EXPECT_DOUBLE_EQ(a.remaining, 5.0);
  a = g.next(q);
  EXPECT_FALSE(a.new_leg);
  EXPECT_FALSE(a.refreshed);
  q.goal = Vec2(3, 5);
  EXPECT_TRUE(g.next(q).refreshed);
  g.reset();
  EXPECT_TRUE(g.next(q).new_leg);
}

TEST(Guide, GridTakesTheLookAheadPointOnItsPathAndRefreshes) {
  int searches = 0;
  GridGuide g(
      [&](const Vec2& from, const Vec2& goal, double, int, bool& found) {
        ++searches;
        found = true;
        return std::vector<Vec2>{from, Vec2(0, 2), Vec2(2, 2), goal};  // an L around something
      },
      nullptr, GridGuideParams{1.0, 5.0});
  GuideRequest q{Vec2(0, 0), Vec2(2, 0), 0.3, 0.0, 0.25, 0, 0.0};
  auto a = g.next(q);
  EXPECT_TRUE(a.new_leg);
  EXPECT_EQ(a.target, Vec2(0, 2));
  EXPECT_DOUBLE_EQ(a.remaining, 6.0);
  q.now = 1.0;
  a = g.next(q);
  EXPECT_FALSE(a.new_leg);
  EXPECT_FALSE(a.refreshed);
  EXPECT_EQ(searches, 1);
  q.now = 6.5;  // past the refresh period
  EXPECT_TRUE(g.next(q).refreshed);
  EXPECT_EQ(searches, 2);
  g.reset();
  EXPECT_TRUE(g.next(q).new_leg);
}

TEST(Guide, TheLookAheadPointIsTheFarthestOneInLineOfSightOfTheBody) {
  // An L-shaped path round the inside corner of a block [0.1, 1] x [0, 0.9]: the point 1.5 m
  // along it, (0.5, 1), lies past the corner, and the straight way to it cuts the block (the
  // law heads straight for its target: a carried pair cut into a door jamb so). With the line
  // of sight the target is the corner point (0, 1); where no path point is in sight, the next.
  const std::vector<Vec2> l{Vec2(0, 0), Vec2(0, 0.25), Vec2(0, 0.5), Vec2(0, 0.75), Vec2(0, 1), Vec2(0.25, 1),
                            Vec2(0.5, 1), Vec2(0.75, 1), Vec2(1, 1), Vec2(1.5, 1)};
  auto search = [&](const Vec2&, const Vec2&, double, int, bool& found) {
    found = true;
    return l;
  };
  auto block = [](const Vec2& p) { return p.x() > 0.1 && p.x() < 1.0 && p.y() < 0.9; };
  auto sight = [&](const Vec2& from, const Vec2& to, double radius, int) {
    EXPECT_DOUBLE_EQ(radius, 0.3) << "the clearance the path was found for";
    for (int k = 0; k <= 50; ++k)
      if (block(from + (to - from) * (k / 50.0))) return false;
    return true;
  };
  const GuideRequest q{Vec2(0, 0), Vec2(1.5, 1), 0.3, 0.0, 0.25, 0, 0.0};
  GridGuide plain(search, nullptr, GridGuideParams{1.5, 5.0});
  EXPECT_EQ(plain.next(q).target, Vec2(0.5, 1));
  GridGuide seeing(search, nullptr, GridGuideParams{1.5, 5.0}, sight);
  EXPECT_EQ(seeing.next(q).target, Vec2(0, 1));
  GridGuide blind(search, nullptr, GridGuideParams{1.5, 5.0},
                  [](const Vec2&, const Vec2&, double, int) { return false; });
  EXPECT_EQ(blind.next(q).target, Vec2(0, 0.25));
}

TEST(Guide, ARouteStillClearIsKeptAtTheRefreshAndABlockedOneIsReplaced) {
  // Two routes round an obstacle that cost nearly the same: the search returns them in turn.
  int searches = 0;
  auto search = [&](const Vec2& from, const Vec2& goal, double, int, bool& found) {
    found = true;
    const double side = (searches++ % 2 == 0) ? 1.0 : -1.0;
    return std::vector<Vec2>{from, Vec2(1, side), goal};
  };
  bool clear = true;
  auto sight = [&](const Vec2&, const Vec2&, double, int) { return clear; };
  GridGuide g(search, nullptr, GridGuideParams{1.0, 5.0}, sight);
  GuideRequest q{Vec2(0, 0), Vec2(2, 0), 0.3, 0.0, 0.25, 0, 0.0};
  EXPECT_TRUE(g.next(q).new_leg);
  const auto first = g.route();
  q.now = 6.0;  // past the refresh period, the route still clear: kept, no new search
  EXPECT_FALSE(g.next(q).refreshed);
  EXPECT_EQ(g.route(), first);
  EXPECT_EQ(searches, 1);
  clear = false;  // something sensed on it: searched anew
  q.now = 12.0;
  EXPECT_TRUE(g.next(q).refreshed);
  EXPECT_EQ(searches, 2);
  EXPECT_NE(g.route(), first);
}

// Issue 10 (the bar's clutter 8): an obstacle sensed beside the route took its room to turn
// away; the route with room to turn from there was a long detour, from a point of which the
// short way had room again, and the carried pair went back and forth between the two until the
// time limit. A route that still passes lengthwise is kept unless the one with room to turn is
// no longer than detour_factor times what is left of it.
TEST(Guide, ARouteThatLostItsRoomToTurnIsKeptLengthwiseRatherThanALongDetour) {
  const std::vector<Vec2> straight{Vec2(0, 0), Vec2(1, 0.2), Vec2(2, 0)};
  std::vector<Vec2> wide_route{Vec2(0, 0), Vec2(0, -3), Vec2(2, -3), Vec2(2, 0)};  // 8 m
  int searches = 0;
  auto search = [&](const Vec2&, const Vec2&, double, int, bool& found) {
    found = true;
    return searches++ == 0 ? straight : wide_route;
  };
  // Room to turn (0.5) is gone ahead; lengthwise (0.3) it still passes.
  auto sight = [&](const Vec2&, const Vec2&, double radius, int) { return radius < 0.4; };
  GridGuide g(search, nullptr, GridGuideParams{1.0, 5.0, 1.5}, sight);
  GuideRequest q{Vec2(0, 0), Vec2(2, 0), 0.5, 0.3, 0.25, 0, 0.0};
  EXPECT_TRUE(g.next(q).new_leg);
  q.now = 6.0;
  EXPECT_FALSE(g.next(q).refreshed);
  EXPECT_EQ(g.route(), straight) << "the 8 m detour replaced a 2 m route";
  EXPECT_EQ(searches, 2);
  q.now = 12.0;  // kept lengthwise since: still clear at that clearance, no new search
  EXPECT_FALSE(g.next(q).refreshed);
  EXPECT_EQ(searches, 2);
  // A route with room to turn hardly longer than what is left is taken.
  GridGuide h(search, nullptr, GridGuideParams{1.0, 5.0, 1.5}, sight);
  searches = 0;
  wide_route = {Vec2(0, 0), Vec2(1, -0.3), Vec2(2, 0)};
  q.now = 0.0;
  h.next(q);
  q.now = 6.0;
  EXPECT_TRUE(h.next(q).refreshed);
  EXPECT_EQ(h.route(), wide_route);
}

// A room wall at x in [5, 5.2] from the south to the north boundary with one doorway, as the
// rooms family draws them (written here, not a shipped scenario).
rimp::scenario::Knowledge doorwayWorld(double door_lo, double door_hi) {
  char yaml[1024];
  std::snprintf(yaml, sizeof yaml, R"(
robot: {radius: 0.25, v_max: 0.4, omega_max: 1.0, initial_pose: [2.0, 1.5, 0.0]}
sensor: {range: 3.0, rays: 101}
workspace:
  boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]
  known:
    - {name: wall_south, vertices: [[5, 0], [5.2, 0], [5.2, %.3f], [5, %.3f]]}
    - {name: wall_north, vertices: [[5, %.3f], [5.2, %.3f], [5.2, 10], [5, 10]]}
regions:
  - {name: r1, polygon: [[7.5, 1], [8.5, 1], [8.5, 2], [7.5, 2]]}
objects:
  - {id: 1, radius: 0.3, prior: {mean: [2, 4], covariance: [[1e-4, 0], [0, 1e-4]]}}
task: F(grasp_1 && F release_1_r1)
truth:
  objects: [{id: 1, position: [2, 4]}]
)", door_lo, door_lo, door_hi, door_hi);
  return rimp::scenario::parseKnowledge(yaml, "doorway.yaml");
}

// The least clearance (to the two jambs) of the path's points within the wall's thickness.
double clearanceInDoorway(const std::vector<Vec2>& path, double door_lo, double door_hi) {
  double least = 1e9;
  for (const auto& p : path)
    if (p.x() > 4.95 && p.x() < 5.25) least = std::min(least, std::min(p.y() - door_lo, door_hi - p.y()));
  return least;
}

struct GuideFixture {
  explicit GuideFixture(rimp::scenario::Knowledge knowledge)
      : k(std::move(knowledge)),
        controller(k.workspace.boundary, k.robot.radius, ReactiveParams::fromScenario(k.robot, k.controller)),
        tracker(k, params.held_covariance), map(k, params), ctx(k, params, controller, tracker, map) {}
  rimp::scenario::Knowledge k;
  ExecutorParams params;
  ReactiveController controller;
  BeliefTracker tracker;
  SensedMap map;
  ExecutionContext ctx;
};

TEST(Guide, TheCarryPathKeepsTheMostClearanceADoorwayAllowsNotTheJamb) {
  // Issue 10: a shortest grid path hugs the jamb nearest the straight line (here the south one:
  // start and goal lie far south of the door), where the carried pair gets pinned. The guide's
  // path goes through the middle: 0.45 m from each jamb of a 0.9 m door, on the 0.1 m grid.
  const double lo = 4.6, hi = 5.5;
  GuideFixture f(doorwayWorld(lo, hi));
  const double narrow = f.ctx.narrowPathRadius(f.controller.carriedBodyRadius(0.3) + f.params.carry_narrow_margin);
  bool found = false;
  const auto path = f.ctx.corridor(Vec2(2.0, 1.5), Vec2(8.0, 1.5), narrow, 1, found);
  ASSERT_TRUE(found);
  EXPECT_GE(clearanceInDoorway(path, lo, hi), 0.45 - 1e-9);
  // Everywhere the path keeps the disk it was searched for clear of the walls.
  for (std::size_t k = 1; k + 1 < path.size(); ++k) EXPECT_TRUE(f.map.freeForDisk(path[k], narrow, 1, f.tracker.beliefs()));
  // ... and with the inflation off (weight 0) it is today's shortest path along the jamb.
  f.params.guide_inflation_weight = 0.0;
  const auto plain = f.ctx.corridor(Vec2(2.0, 1.5), Vec2(8.0, 1.5), narrow, 1, found);
  ASSERT_TRUE(found);
  EXPECT_LT(clearanceInDoorway(plain, lo, hi), narrow + 0.1);
}

TEST(Guide, TheLengthwiseCarryPathFitsTheNarrowestDoorwayOfTheRoomsFamily) {
  // Hard rooms draw doors from 0.8 m and objects up to rho = 0.3 m: the capsule the carrying
  // law moves (0.35 m half-width) passes lengthwise with 5 cm each side. The lengthwise path
  // (as CarryReleaseBehaviour asks for it) must exist there, or the pair is sent straight at the
  // wall, also where the grid's cell centres fall worst (4.95 and 5.05 here, 0.35 m from a jamb).
  const double lo = 4.6, hi = 5.4;
  GuideFixture f(doorwayWorld(lo, hi));
  const double narrow = f.ctx.narrowPathRadius(f.controller.carriedBodyRadius(0.3) + f.params.carry_narrow_margin);
  bool found = false;
  const auto path = f.ctx.corridor(Vec2(2.0, 7.0), Vec2(8.0, 7.0), narrow, 1, found);
  ASSERT_TRUE(found) << "no lengthwise path through a 0.8 m door for radius " << narrow;
  EXPECT_GE(clearanceInDoorway(path, lo, hi), 0.4 - 0.05 - 1e-9);  // the door's middle, within half a cell
  // With the old width (carry_path_margin on the carried radius) no path existed.
  EXPECT_FALSE((f.ctx.corridor(Vec2(2.0, 7.0), Vec2(8.0, 7.0), f.controller.carriedBodyRadius(0.3) + f.params.carry_path_margin, 1, found), found));
}

}  // namespace
