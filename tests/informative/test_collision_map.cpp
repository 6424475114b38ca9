#include "rimp/informative/collision_map.hpp"
#include "rimp/informative/planning_context.hpp"

#include "hard_problems.hpp"
#include "reference_problems.hpp"

#include "rimp/informative/informative_planner.hpp"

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

// The clearance field only answers what it can prove; the answers must be FCL's everywhere,
// near obstacles (the FCL band), far from them (the cache) and outside the boundary.
TEST(CollisionMap, ClearanceCacheGivesFclsAnswersOnClutteredMaps) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    testing::HardSceneSpec spec;
    spec.walls = 12;
    spec.disks = 25;
    const PlanningMap planning_map = testing::hardScene(spec, seed).map;
    const CollisionMap cached(planning_map);
    const CollisionMap reference(planning_map, false);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> coordinate(-0.5, spec.size + 0.5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int disagreements = 0;
    for (int k = 0; k < 4000; ++k) {
      const Vec2 a(coordinate(rng), coordinate(rng));
      const Vec2 b = a + Vec2(unit(rng) - 0.5, unit(rng) - 0.5) * (k % 2 ? 1.5 : 6.0);
      const double r = k % 3 ? 0.25 : 0.05 + 0.6 * unit(rng);
      disagreements += cached.isDiskFree(a, r) != reference.isDiskFree(a, r);
      disagreements += cached.isSweptDiskFree(a, b, r) != reference.isSweptDiskFree(a, b, r);
      // A certified line of sight is free for the exact visibility test too.
      if (cached.certifySegment(a, b, 0.0) > 0)
        disagreements += !estimation::isSegmentFree({planning_map.boundary, planning_map.polygons, planning_map.disks}, a, b);
    }
    EXPECT_EQ(disagreements, 0) << "seed " << seed;
    EXPECT_GT(cached.cachedAnswers(), 4 * cached.fclAnswers()) << "the cache should answer most queries";
    EXPECT_EQ(reference.cachedAnswers(), 0);
  }
}

TEST(CollisionMap, ExtendedMapAnswersLikeOneBuiltWhole) {
  testing::HardSceneSpec spec;
  const PlanningMap whole = testing::hardScene(spec, 7).map;
  PlanningMap part = whole;
  part.polygons.resize(whole.polygons.size() / 2);
  part.disks.resize(whole.disks.size() / 3);
  CollisionMap grown(part);
  grown.precompute();  // tiles computed before the update must be recomputed where it matters
  ASSERT_TRUE(grown.extend(whole));
  EXPECT_TRUE(sameMap(grown.map(), whole));
  const CollisionMap reference(whole, false);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coordinate(0.0, spec.size);
  int disagreements = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec2 a(coordinate(rng), coordinate(rng));
    const Vec2 b(coordinate(rng), coordinate(rng));
    disagreements += grown.isDiskFree(a, 0.25) != reference.isDiskFree(a, 0.25);
    disagreements += grown.isSweptDiskFree(a, a + 0.2 * (b - a), 0.25) != reference.isSweptDiskFree(a, a + 0.2 * (b - a), 0.25);
  }
  EXPECT_EQ(disagreements, 0);
  // Not an extension: a removed obstacle, a moved boundary.
  PlanningMap fewer = whole;
  fewer.disks.pop_back();
  EXPECT_FALSE(grown.extend(fewer));
  PlanningMap moved = whole;
  moved.boundary[0].x() -= 0.1;
  EXPECT_FALSE(grown.extend(moved));
  EXPECT_TRUE(sameMap(grown.map(), whole));
}

// The planner keeps its collision map between requests: the same answers as a fresh planner,
// on the same map, on a grown one and on a different one.
TEST(InformativePlanner, KeptCollisionMapPlansLikeAFreshPlanner) {
  testing::HardSceneSpec spec;
  spec.objects = 8;
  spec.eps = 1e-3;
  spec.noise_floor = 0.01;
  InformativePlanner kept;
  PlanRequest request = testing::hardScene(spec, 5);
  request.params.max_iterations = 300;
  const PlanRequest other = [&] {
    PlanRequest r = testing::hardScene(spec, 6);
    r.params.max_iterations = 300;
    return r;
  }();
  PlanningMap part = request.map;
  part.disks.resize(part.disks.size() / 2);
  kept.updateMap(part);
  for (const PlanRequest& r : {request, request, other, request}) {
    const PlanResult a = kept.plan(r);
    const PlanResult b = InformativePlanner().plan(r);
    ASSERT_EQ(a.outcome, b.outcome) << a.reason;
    EXPECT_EQ(a.stats.cost, b.stats.cost);
    ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
    for (std::size_t k = 0; k < a.waypoints.size(); ++k) EXPECT_EQ(a.waypoints[k].position, b.waypoints[k].position);
    EXPECT_GT(kept.lastSetupSeconds(), 0.0);
  }
}

// Planning contexts over the cache find the same sensing region and geodesic field as over FCL.
TEST(PlanningContext, CachedMapGivesTheSameRegionAndField) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    testing::HardSceneSpec spec;
    const PlanRequest request = testing::hardScene(spec, seed);
    const PlanningContext fast(request);
    const PlanningContext exact(request, std::make_shared<CollisionMap>(request.map, false));
    EXPECT_EQ(fast.sensingRegion(), exact.sensingRegion()) << "seed " << seed;
    EXPECT_EQ(fast.distanceToRegion(), exact.distanceToRegion()) << "seed " << seed;
    EXPECT_EQ(fast.distanceToTarget(), exact.distanceToTarget()) << "seed " << seed;
    EXPECT_EQ(fast.infeasibility(), exact.infeasibility());
  }
}

}  // namespace
}  // namespace rimp::informative
