#include "rimp/sim/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "sim_fixtures.hpp"

namespace rimp::sim {
namespace {

using geometry::Disk;
using geometry::Polygon;
using geometry::Vec2;

scenario::ScenarioWithTruth mixedWorld() {
  auto s = test::room(12.0, 10.0);
  test::addKnown(s, "L", test::lShape());
  Polygon pentagon;
  for (int i = 0; i < 5; ++i)
    pentagon.push_back(Vec2(9.0, 7.0) + 0.8 * Vec2(std::cos(2 * M_PI * i / 5), std::sin(2 * M_PI * i / 5)));
  test::addUnknownPolygon(s, "pentagon", pentagon);
  test::addUnknownDisk(s, "rock", {2.0, 8.0}, 0.5);
  test::addRecognizable(s, "shelf", {{8, 1}, {11, 1}, {11, 2}, {9, 2}, {9, 4}, {8, 4}});
  test::addObject(s, 1, 0.2, {7.0, 5.0});
  return s;
}

// Exact planar clearance of a disk in mixedWorld(), written independently of the simulator.
double planarClearance(const scenario::ScenarioWithTruth& s, const Disk& body) {
  const Polygon& boundary = s.knowledge.workspace.boundary;
  double best = geometry::contains(boundary, body.center)
                    ? geometry::distanceToBoundary(boundary, body.center) - body.radius
                    : -1.0;
  for (const auto& k : s.knowledge.workspace.known)
    best = std::min(best, geometry::signedDistance(k.vertices, body.center) - body.radius);
  for (const auto& r : s.truth.recognizable)
    best = std::min(best, geometry::signedDistance(r.vertices, body.center) - body.radius);
  for (const auto& u : s.truth.unknown_obstacles)
    best = std::min(best, u.is_disk ? (body.center - u.disk.center).norm() - u.disk.radius - body.radius
                                    : geometry::signedDistance(u.polygon, body.center) - body.radius);
  for (const auto& [id, p] : s.truth.object_positions)
    best = std::min(best, (body.center - p).norm() - 0.2 - body.radius);
  return best;
}

TEST(World, FclClearanceMatchesExactPlanarClearanceEverywhere) {
  const auto s = mixedWorld();
  World world(s, 1e-4);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(0.3, 11.7), y(0.3, 9.7);
  int free_samples = 0, colliding_samples = 0;
  for (int i = 0; i < 600; ++i) {
    const Disk body{{x(rng), y(rng)}, 0.25};
    const double exact = planarClearance(s, body);
    const bool collides = world.collision(body, {}).has_value();
    if (exact > 1e-3) {
      ++free_samples;
      EXPECT_FALSE(collides) << geometry::toString(body.center);
      EXPECT_NEAR(world.clearance(body, {}).overall, exact, 1e-6) << geometry::toString(body.center);
    } else if (exact < -1e-3) {
      ++colliding_samples;
      EXPECT_TRUE(collides) << geometry::toString(body.center);
    }
  }
  EXPECT_GT(free_samples, 100);
  EXPECT_GT(colliding_samples, 50);
  EXPECT_EQ(world.fclFallbacks(), 0u);
}

TEST(World, ClearanceNamesTheNearestObstacleAndSeparatesStaticFromMovable) {
  const auto s = mixedWorld();
  World world(s, 1e-4);
  // 0.1 m from object 1's surface, far from every static obstacle but the L (x = 5 edge: 1.25).
  const Disk body{{7.0 - 0.55, 5.0}, 0.25};
  const BodyClearance c = world.clearance(body, {});
  EXPECT_NEAR(c.overall, 0.1, 1e-5);
  ASSERT_TRUE(c.overall_with);
  EXPECT_EQ(world.describe(*c.overall_with), "object 1");
  EXPECT_NEAR(c.obstacles, 1.2, 1e-5);
  ASSERT_TRUE(c.obstacles_with);
  EXPECT_EQ(world.describe(*c.obstacles_with), "known polygon 'L'");
  Exclusions without_object;
  without_object.objects = {1};
  EXPECT_NEAR(world.clearance(body, without_object).overall, 1.2, 1e-5);
}

TEST(World, TouchingWithinTheContactToleranceIsNotACollision) {
  const auto s = mixedWorld();
  World world(s, 1e-4);
  const Disk touching{{7.0 - 0.45, 5.0}, 0.25};  // exactly touching object 1
  EXPECT_FALSE(world.collision(touching, {}));
  const Disk penetrating{{7.0 - 0.449, 5.0}, 0.25};  // 1 mm into it
  const auto hit = world.collision(penetrating, {});
  ASSERT_TRUE(hit);
  EXPECT_EQ(world.describe(*hit), "object 1");
}

TEST(World, BodyOutsideTheBoundaryCollidesWithTheWall) {
  const auto s = mixedWorld();
  World world(s, 1e-4);
  const auto hit = world.collision({{-1.0, 5.0}, 0.25}, {});
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->kind, ObstacleKind::Wall);
  EXPECT_LT(world.clearance({{-1.0, 5.0}, 0.25}, {}).obstacles, -1.0);
}

TEST(World, LineOfSightIsBlockedByEachObstacleKindAndRespectsExclusions) {
  const auto s = mixedWorld();
  World world(s, 1e-4);
  EXPECT_TRUE(world.segmentFree({1.0, 1.0}, {3.0, 1.0}, {}));
  EXPECT_FALSE(world.segmentFree({3.0, 4.0}, {6.0, 4.0}, {}));     // through the L
  EXPECT_FALSE(world.segmentFree({1.0, 8.0}, {3.0, 8.0}, {}));     // through the rock
  EXPECT_FALSE(world.segmentFree({6.0, 5.0}, {8.0, 5.0}, {}));     // through object 1
  EXPECT_FALSE(world.segmentFree({7.5, 3.0}, {10.0, 3.0}, {}));    // through the shelf
  EXPECT_FALSE(world.segmentFree({1.0, 1.0}, {13.0, 1.0}, {}));    // leaves the workspace
  Exclusions object;
  object.objects = {1};
  EXPECT_TRUE(world.segmentFree({6.0, 5.0}, {8.0, 5.0}, object));
}

// castRay skips a polygon whose bounding disk the ray cannot reach within the nearest hit so
// far; the hits must be exactly those of testing every edge of every obstacle.
TEST(World, RayCastsAreTheNearestHitOverEveryObstaclesEdges) {
  const auto s = mixedWorld();
  World world(s, 1e-4);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(0.1, 11.9), y(0.1, 9.9), angle(-M_PI, M_PI);
  int hits = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec2 origin{x(rng), y(rng)};
    const double a = angle(rng);
    const Vec2 direction{std::cos(a), std::sin(a)};
    const double range = i % 2 == 0 ? 4.0 : 30.0;
    std::optional<double> exact;
    const auto take = [&](std::optional<double> t) {
      if (t && *t <= range && (!exact || *t < *exact)) exact = t;
    };
    take(geometry::rayPolygonIntersection(origin, direction, s.knowledge.workspace.boundary));
    for (const auto& k : s.knowledge.workspace.known) take(geometry::rayPolygonIntersection(origin, direction, k.vertices));
    for (const auto& r : s.truth.recognizable) take(geometry::rayPolygonIntersection(origin, direction, r.vertices));
    for (const auto& u : s.truth.unknown_obstacles)
      take(u.is_disk ? geometry::rayDiskIntersection(origin, direction, u.disk)
                     : geometry::rayPolygonIntersection(origin, direction, u.polygon));
    for (const auto& [id, p] : s.truth.object_positions) take(geometry::rayDiskIntersection(origin, direction, Disk{p, 0.2}));
    const RayHit hit = world.castRay(origin, direction, range, {});
    if (exact) {
      ++hits;
      EXPECT_NEAR(hit.range, *exact, 1e-9) << "ray " << i;  // the same edge, up to its vertex order
      EXPECT_TRUE(hit.what.has_value()) << "ray " << i;
    } else {
      EXPECT_EQ(hit.range, range) << "ray " << i;
      EXPECT_FALSE(hit.what.has_value()) << "ray " << i;
    }
  }
  EXPECT_GT(hits, 1000);  // the rays do meet things
}

TEST(World, MalformedObstaclesAreRejectedWithTheirName) {
  auto s = test::room();
  test::addKnown(s, "bowtie", {{3, 3}, {5, 5}, {5, 3}, {3, 5}});
  try {
    World world(s, 1e-4);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("known polygon 'bowtie'"), std::string::npos) << e.what();
  }
  auto t = test::room();
  test::addObject(t, 1, 0.2, {5, 5});
  t.truth.object_positions.clear();
  EXPECT_THROW(World(t, 1e-4), std::invalid_argument);
}

}  // namespace
}  // namespace rimp::sim
