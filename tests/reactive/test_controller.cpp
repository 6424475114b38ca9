// ReactiveController::step (reactive.md §3) on single observations.
#include "kinematic_world.hpp"
#include "rimp/reactive/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rimp::reactive {
namespace {

using testing::KinematicWorld;

const Polygon kWorkspace{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
const Polygon kL{{4, 2}, {7, 2}, {7, 3}, {5, 3}, {5, 6}, {4, 6}};

Observation observe(const KinematicWorld& w, const geometry::Pose2& pose, const Vec2& target, int rays = 360) {
  Observation o;
  o.pose = pose;
  o.target = target;
  o.scan = w.scan(pose, testing::fullTurnAngles(rays), 3.0);
  return o;
}

TEST(ReactiveController, StopsWithinTheGoalTolerance) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {}};
  const auto cmd = c.step(observe(w, {{2, 2}, 0.0}, Vec2(2.05, 2.0)));
  EXPECT_EQ(cmd.status, CommandStatus::kReached);
  EXPECT_EQ(cmd.v, 0.0);
  EXPECT_EQ(cmd.omega, 0.0);
}

TEST(ReactiveController, InOpenSpaceDrivesStraightAtTheTarget) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {}};
  const auto cmd = c.step(observe(w, {{2, 5}, 0.0}, Vec2(8, 5)));
  EXPECT_EQ(cmd.status, CommandStatus::kMoving);
  EXPECT_GT(cmd.v, 0.0);
  EXPECT_NEAR(cmd.omega, 0.0, 1e-9);
  EXPECT_LE(cmd.v, c.params().v_max);
}

TEST(ReactiveController, MasksRaysThatSeeFamiliarPolygonsOnly) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  c.setFamiliarPolygons({kL});
  KinematicWorld w{kWorkspace, {kL}, {{Vec2(2, 8), 0.4}}};
  const auto o = observe(w, {{3, 4}, 0.0}, Vec2(9, 9));
  const auto cmd = c.step(o);
  int hits_on_l = 0;
  for (std::size_t j = 0; j < o.scan.ranges.size(); ++j) {
    if (o.scan.ranges[j] >= 3.0) continue;
    const Vec2 p = o.pose.position + o.scan.ranges[j] * Vec2(std::cos(o.scan.angles[j]), std::sin(o.scan.angles[j]));
    if (geometry::distanceToBoundary(kL, p) < 1e-6) ++hits_on_l;
  }
  EXPECT_GT(hits_on_l, 0);
  EXPECT_EQ(cmd.masked_rays, hits_on_l);
}

TEST(ReactiveController, RebuildsOnlyWhenTheFamiliarPolygonsChange) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  EXPECT_TRUE(c.setFamiliarPolygons({kL}));
  const auto before = c.map(0.25);
  EXPECT_FALSE(c.setFamiliarPolygons({kL}));
  EXPECT_EQ(c.map(0.25), before);  // same object: nothing was rebuilt
  EXPECT_TRUE(c.setFamiliarPolygons({kL}, {0.3}));
  EXPECT_NE(c.map(0.25), before);
  ASSERT_NE(c.map(0.55), nullptr);
  EXPECT_EQ(before->trees().size(), 1u);  // the old map stays valid for whoever holds it
}

TEST(ReactiveController, CarryingWithoutAMapForThatRadiusIsAClearError) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {}};
  auto o = observe(w, {{2, 5}, 0.0}, Vec2(8, 5));
  o.carried_radius = 0.3;
  try {
    c.step(o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos) << e.what();
  }
}

TEST(ReactiveController, BlockedWhenTheBodyTouchesAnUnknownObstacle) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {{Vec2(2.6, 5), 0.4}}};
  const auto cmd = c.step(observe(w, {{2, 5}, 0.0}, Vec2(8, 5)));
  EXPECT_EQ(cmd.status, CommandStatus::kBlocked);
  EXPECT_EQ(cmd.v, 0.0);
}

TEST(ReactiveController, InsideAFamiliarPolygonItStops) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  c.setFamiliarPolygons({kL});
  KinematicWorld w{kWorkspace, {}, {}};
  const auto cmd = c.step(observe(w, {{4.5, 4}, 0.0}, Vec2(8, 5)));
  EXPECT_EQ(cmd.status, CommandStatus::kInsideObstacle);
}

TEST(ReactiveController, RejectsInvalidParameters) {
  ReactiveParams p;
  p.v_max = 0.0;
  EXPECT_THROW(ReactiveController(kWorkspace, 0.25, p), std::invalid_argument);
  ReactiveParams q;
  q.controller.p = 21.0;
  EXPECT_THROW(ReactiveController(kWorkspace, 0.25, q), std::invalid_argument);
}

TEST(RebaseReturns, AtTheScanPoseReproducesTheRanges) {
  KinematicWorld w{kWorkspace, {kL}, {{Vec2(2, 8), 0.4}}};
  const geometry::Pose2 pose{{3, 4}, 0.3};
  const auto angles = testing::fullTurnAngles(360);
  const Scan s = w.scan(pose, angles, 3.0);
  std::vector<Vec2> hits;
  std::vector<double> gaps;
  for (std::size_t j = 0; j < angles.size(); ++j) {
    hits.push_back(s.ranges[j] < 3.0 ? Vec2(pose.position + s.ranges[j] * Vec2(std::cos(pose.psi + angles[j]), std::sin(pose.psi + angles[j])))
                                     : Vec2(std::nan(""), std::nan("")));
    gaps.push_back(0.3);
  }
  const auto r = rebaseReturns(hits, gaps, pose.position, pose.psi, angles, 3.0, true);
  for (std::size_t j = 0; j < angles.size(); ++j) EXPECT_NEAR(r[j], s.ranges[j], 1e-9) << j;
}

TEST(RebaseReturns, FromAShiftedPoseMatchesAFreshScanOfAConvexObstacle) {
  KinematicWorld w{Polygon{{-50, -50}, {50, -50}, {50, 50}, {-50, 50}}, {}, {{Vec2(2, 0), 0.5}}};
  const auto angles = testing::fullTurnAngles(720);
  const Scan s = w.scan({{0, 0}, 0.0}, angles, 3.0);
  std::vector<Vec2> hits;
  for (std::size_t j = 0; j < angles.size(); ++j) {
    hits.push_back(s.ranges[j] < 3.0 ? Vec2(s.ranges[j] * Vec2(std::cos(angles[j]), std::sin(angles[j])))
                                     : Vec2(std::nan(""), std::nan("")));
  }
  const std::vector<double> gaps(angles.size(), 0.3);
  const geometry::Pose2 moved{{0.3, 0.1}, 0.2};
  const auto r = rebaseReturns(hits, gaps, moved.position, moved.psi, angles, 3.0, true);
  const Scan fresh = w.scan(moved, angles, 3.0);
  // Only the side seen from both poses is comparable; the closest return must agree.
  const double rmin = *std::min_element(r.begin(), r.end());
  const double fmin = *std::min_element(fresh.ranges.begin(), fresh.ranges.end());
  EXPECT_NEAR(rmin, fmin, 2e-3);
}

}  // namespace
}  // namespace rimp::reactive
