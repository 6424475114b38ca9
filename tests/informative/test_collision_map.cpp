#include "rimp/informative/collision_map.hpp"
#include "rimp/informative/planning_context.hpp"

#include "reference_problems.hpp"

#include <gtest/gtest.h>

#include <ompl/base/spaces/RealVectorStateSpace.h>

namespace rimp::informative {
namespace {

using testing::rectangle;

PlanningMap wallMap() {
  PlanningMap map;
  map.boundary = rectangle(0, 0, 10, 10);
  map.polygons.push_back(rectangle(4.0, 0.0, 4.5, 7.0));
  map.disks.push_back({Vec2(2.0, 8.0), 0.5});
  return map;
}

TEST(CollisionMap, DiskIsFreeOnlyInsideTheBoundaryAndAwayFromObstacles) {
  const CollisionMap map(wallMap());
  EXPECT_TRUE(map.isDiskFree(Vec2(1.0, 1.0), 0.2));
  EXPECT_FALSE(map.isDiskFree(Vec2(0.1, 1.0), 0.2));   // crosses the boundary
  EXPECT_FALSE(map.isDiskFree(Vec2(-1.0, 1.0), 0.2));  // outside
  EXPECT_FALSE(map.isDiskFree(Vec2(4.25, 3.0), 0.2));  // centre inside the wall
  EXPECT_FALSE(map.isDiskFree(Vec2(3.85, 3.0), 0.2));  // touches the wall
  EXPECT_TRUE(map.isDiskFree(Vec2(3.75, 3.0), 0.2));
  EXPECT_FALSE(map.isDiskFree(Vec2(2.0, 8.6), 0.2));   // touches the disk
  EXPECT_TRUE(map.isDiskFree(Vec2(2.0, 8.8), 0.2));
}

TEST(CollisionMap, SweptDiskCatchesObstaclesBetweenFreeEnds) {
  const CollisionMap map(wallMap());
  EXPECT_FALSE(map.isSweptDiskFree(Vec2(3.5, 3.0), Vec2(5.0, 3.0), 0.2));  // through the wall
  EXPECT_TRUE(map.isSweptDiskFree(Vec2(3.5, 7.5), Vec2(5.0, 7.5), 0.2));   // above it
  // Both ends free, the corner (4.0, 7.0) is 0.177 m from this segment: the disk clips it.
  EXPECT_FALSE(map.isSweptDiskFree(Vec2(3.5, 7.0), Vec2(4.0, 7.5), 0.2 + 0.01 + 0.2));
  EXPECT_TRUE(map.isSweptDiskFree(Vec2(3.5, 7.0), Vec2(4.0, 7.5), 0.2));  // 0.354 m clearance
  EXPECT_FALSE(map.isSweptDiskFree(Vec2(1.0, 8.0), Vec2(3.0, 8.0), 0.2));  // through the disk
}

TEST(CollisionMap, AgreesWithAnalyticDistancesOnRandomQueries) {
  const PlanningMap spec = wallMap();
  const CollisionMap map(spec);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> coordinate(-0.5, 10.5);
  int disagreements = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 a(coordinate(rng), coordinate(rng));
    const Vec2 b = a + Vec2(coordinate(rng) - 5.0, coordinate(rng) - 5.0) * 0.2;
    const double r = 0.2;
    bool expected = geometry::contains(spec.boundary, a) && geometry::contains(spec.boundary, b) &&
                    geometry::segmentPolygonDistance(a, b, spec.polygons[0]) > r &&
                    geometry::distanceToSegment(a, b, spec.disks[0].center) > spec.disks[0].radius + r;
    // Inside the boundary by at least r along the whole segment (convex boundary: ends suffice).
    expected = expected && geometry::distanceToBoundary(spec.boundary, a) > r &&
               geometry::distanceToBoundary(spec.boundary, b) > r;
    const double margin = std::min({std::abs(geometry::segmentPolygonDistance(a, b, spec.polygons[0]) - r),
                                    std::abs(geometry::distanceToSegment(a, b, spec.disks[0].center) - 0.7),
                                    std::abs(geometry::distanceToBoundary(spec.boundary, a) - r),
                                    std::abs(geometry::distanceToBoundary(spec.boundary, b) - r)});
    if (margin < 1e-6) continue;  // skip grazing contacts
    if (map.isSweptDiskFree(a, b, r) != expected) ++disagreements;
  }
  EXPECT_EQ(disagreements, 0);
}

}  // namespace
}  // namespace rimp::informative
