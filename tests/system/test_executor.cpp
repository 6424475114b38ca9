// ActionExecutor's map keeping on synthetic scans (no simulator): what the planner is sent.
#include "rimp/reactive/action_executor.hpp"
#include "rimp/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

namespace {

using rimp::geometry::Vec2;
using rimp::reactive::ActionExecutor;
using rimp::reactive::StepInput;

rimp::scenario::Knowledge knowledge() {
  return rimp::scenario::loadScenarioWithTruth(RIMP_SOURCE_DIR "/deploy/scenarios/single_object.yaml").knowledge;
}

// A full-turn scan of 101 rays from `pose` that sees the straight segments [a, b] only.
rimp::reactive::Scan scanOfSegments(const rimp::geometry::Pose2& pose, const std::vector<std::pair<Vec2, Vec2>>& segs,
                                    double rmax) {
  rimp::reactive::Scan s;
  s.range_max = rmax;
  for (int i = 0; i < 101; ++i) {
    const double angle = -M_PI + 2.0 * M_PI * (i + 0.5) / 101.0;
    const Vec2 d(std::cos(pose.psi + angle), std::sin(pose.psi + angle));
    double range = rmax;
    for (const auto& [a, b] : segs) {
      const Vec2 e = b - a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::abs(den) < 1e-12) continue;
      const Vec2 w = a - pose.position;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;
      const double u = (w.x() * d.y() - w.y() * d.x()) / den;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) range = std::min(range, t);
    }
    s.angles.push_back(angle);
    s.ranges.push_back(range);
  }
  return s;
}

TEST(ActionExecutorMap, ASensedFaceNextToTheRobotNeverPutsThePlannersStartInCollision) {
  const auto k = knowledge();
  ActionExecutor ex(k);
  StepInput in;
  in.pose = {{1.0, 1.0}, 0.0};
  // A face 0.27 m ahead (2 cm from the body) and one 1.5 m to the north: both are obstacles.
  in.scan = scanOfSegments(in.pose, {{Vec2(1.27, 0.5), Vec2(1.27, 1.5)}, {Vec2(0.5, 2.5), Vec2(1.5, 2.5)}}, 3.0);
  ex.step(in);
  const auto map = ex.planningMap(1);
  const double r = k.robot.radius;
  int near_face = 0;
  for (const auto& poly : map.polygons) {
    EXPECT_GT(rimp::geometry::signedDistance(poly, in.pose.position), r);
    if (rimp::geometry::signedDistance(poly, Vec2(1.27, 1.0)) < 0.05) ++near_face;
  }
  for (const auto& d : map.disks) {
    EXPECT_GT((d.center - in.pose.position).norm(), r + d.radius);
    if ((d.center - Vec2(1.27, 1.0)).norm() < 0.6) ++near_face;
  }
  EXPECT_GT(near_face, 0) << "the close face must stay on the map (as small disks)";
  bool north = false;
  for (const auto& poly : map.polygons) north = north || rimp::geometry::signedDistance(poly, Vec2(1.0, 2.5)) < 0.05;
  EXPECT_TRUE(north) << "the far face becomes a hull polygon";
}

TEST(ActionExecutorMap, AReturnThatLaterRaysPassBeyondIsErased) {
  const auto k = knowledge();
  ActionExecutor ex(k);
  StepInput in;
  in.pose = {{1.0, 1.0}, 0.0};
  in.scan = scanOfSegments(in.pose, {{Vec2(2.0, 0.7), Vec2(2.0, 1.3)}}, 3.0);  // something 1 m ahead
  auto out = ex.step(in);
  EXPECT_TRUE(out.map_changed);
  auto covers = [&](const rimp::plan::PlanningMap& m) {
    for (const auto& poly : m.polygons)
      if (rimp::geometry::signedDistance(poly, Vec2(2.0, 1.0)) < 0.1) return true;
    for (const auto& d : m.disks)
      if ((d.center - Vec2(2.0, 1.0)).norm() < d.radius + 0.1) return true;
    return false;
  };
  EXPECT_TRUE(covers(ex.planningMap(1)));
  in.scan = scanOfSegments(in.pose, {}, 3.0);  // now nothing there
  out = ex.step(in);
  EXPECT_TRUE(out.map_changed);
  EXPECT_FALSE(covers(ex.planningMap(1)));
}

}  // namespace
