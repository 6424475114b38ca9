#include "rimp/geometry/polygon.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using namespace rimp::geometry;

namespace {
Polygon square(double s) { return {{0, 0}, {s, 0}, {s, s}, {0, s}}; }
Polygon lShape() { return {{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}}; }
}  // namespace

TEST(Polygon, SignedAreaIsPositiveForCounterClockwise) {
  EXPECT_DOUBLE_EQ(signedArea(square(2)), 4.0);
  Polygon cw = square(2);
  std::reverse(cw.begin(), cw.end());
  EXPECT_DOUBLE_EQ(signedArea(cw), -4.0);
  EXPECT_DOUBLE_EQ(signedArea(counterClockwise(cw)), 4.0);
}

TEST(Polygon, CentroidOfLShapeIsAreaWeighted) {
  const Vec2 c = centroid(lShape());
  // Two rectangles: [0,3]x[0,1] (area 3, centre (1.5,0.5)) and [0,1]x[1,3] (area 2, centre (0.5,2)).
  EXPECT_NEAR(c.x(), (3 * 1.5 + 2 * 0.5) / 5.0, 1e-12);
  EXPECT_NEAR(c.y(), (3 * 0.5 + 2 * 2.0) / 5.0, 1e-12);
}

TEST(Polygon, SelfIntersectingBowTieIsNotSimple) {
  EXPECT_TRUE(isSimple(square(1)));
  EXPECT_TRUE(isSimple(lShape()));
  EXPECT_FALSE(isSimple({{0, 0}, {1, 1}, {1, 0}, {0, 1}}));
  EXPECT_FALSE(isSimple({{0, 0}, {1, 0}}));
  EXPECT_FALSE(isSimple({{0, 0}, {1, 0}, {2, 0}}));  // zero area
}

TEST(Polygon, StrictConvexityRejectsCollinearAndReflexVertices) {
  EXPECT_TRUE(isStrictlyConvex(square(1)));
  EXPECT_FALSE(isStrictlyConvex(lShape()));
  EXPECT_FALSE(isStrictlyConvex({{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}}));
}

TEST(Polygon, HullPocketsAreTheHullsRegionsOutsideThePolygon) {
  // U shape: one pocket between the arms; the convex square and a collinear vertex have none.
  const Polygon u{{0, 0}, {6, 0}, {6, 4}, {4, 4}, {4, 2}, {2, 2}, {2, 4}, {0, 4}};
  const Polygon hull = convexHull(std::vector<Vec2>(u.begin(), u.end()));
  EXPECT_NEAR(signedArea(hull), 24.0, 1e-12);
  const auto pockets = hullPockets(u);
  ASSERT_EQ(pockets.size(), 1u);
  EXPECT_NEAR(signedArea(pockets[0]), 4.0, 1e-12);  // counter-clockwise, the 2 x 2 notch
  EXPECT_TRUE(contains(pockets[0], Vec2(3, 3)));
  EXPECT_NEAR(signedArea(u) + signedArea(pockets[0]), signedArea(hull), 1e-12);
  EXPECT_TRUE(hullPockets({{0, 0}, {4, 0}, {4, 4}, {0, 4}}).empty());
  EXPECT_TRUE(hullPockets({{0, 0}, {2, 0}, {4, 0}, {4, 4}, {0, 4}}).empty());
  // Two pockets, clockwise input.
  const Polygon h{{0, 0}, {0, 4}, {1, 4}, {1, 3}, {2, 3}, {2, 4}, {3, 4}, {3, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 0}};
  EXPECT_EQ(hullPockets(h).size(), 2u);
}

TEST(Polygon, ContainsCountsBoundaryAsInside) {
  EXPECT_TRUE(contains(lShape(), {0.5, 2.5}));
  EXPECT_FALSE(contains(lShape(), {2.0, 2.0}));
  EXPECT_TRUE(contains(lShape(), {3.0, 0.5}));
  EXPECT_NEAR(signedDistance(lShape(), {2.0, 2.0}), 1.0, 1e-12);  // to the edge x = 1
  EXPECT_NEAR(signedDistance(lShape(), {0.5, 0.25}), -0.25, 1e-12);
}

TEST(Polygon, RayHitsNearestEdge) {
  auto t = rayPolygonIntersection({-1, 0.5}, {1, 0}, square(1));
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 1.0, 1e-12);
  EXPECT_FALSE(rayPolygonIntersection({-1, 0.5}, {-1, 0}, square(1)).has_value());
  auto d = rayDiskIntersection({0, 0}, {1, 0}, Disk{{3, 0}, 1});
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 2.0, 1e-12);
}

TEST(Polygon, SegmentDistances) {
  EXPECT_DOUBLE_EQ(segmentDistance({0, 0}, {2, 2}, {0, 2}, {2, 0}), 0.0);
  EXPECT_NEAR(segmentDistance({0, 0}, {1, 0}, {0, 1}, {1, 1}), 1.0, 1e-12);
  EXPECT_NEAR(segmentPolygonDistance({-2, 0.5}, {-1, 0.5}, square(1)), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(segmentPolygonDistance({-2, 0.5}, {2, 0.5}, square(1)), 0.0);
}

TEST(Angles, WrapToHalfOpenInterval) {
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(0.5), 0.5, 1e-12);
}

// The one Sutherland–Hodgman clip and collinear-vertex removal (reactive LF, collars, sim).
TEST(Polygon, ClipHalfPlaneKeepsTheSideTheNormalPointsTo) {
  const rimp::geometry::Polygon square{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const auto left = rimp::geometry::clipHalfPlane(square, {1.0, 0.0}, {-1.0, 0.0});
  EXPECT_NEAR(rimp::geometry::signedArea(left), 2.0, 1e-12);
  for (const auto& v : left) EXPECT_LE(v.x(), 1.0 + 1e-12);
  EXPECT_TRUE(rimp::geometry::clipHalfPlane(square, {3.0, 0.0}, {1.0, 0.0}).empty());
  EXPECT_EQ(rimp::geometry::clipHalfPlane(square, {-1.0, 0.0}, {1.0, 0.0}).size(), 4u);
}

TEST(Polygon, RemoveCollinearVerticesDropsRepeatsAndStraightOnesAndOptionallyKeepsSpikes) {
  const rimp::geometry::Polygon p{{0, 0}, {1, 0}, {2, 0}, {2, 2}, {2, 2}, {0, 2}};
  const auto q = rimp::geometry::removeCollinearVertices(p, {1e-9, 1e-9});
  EXPECT_EQ(q.size(), 4u);
  EXPECT_NEAR(rimp::geometry::signedArea(q), 4.0, 1e-12);
  // A spike (0,2) -> (0,3) -> back: removed by default, kept with keep_spikes.
  const rimp::geometry::Polygon s{{0, 0}, {2, 0}, {2, 2}, {0, 2}, {0, 3}, {0, 2.5}};
  EXPECT_LT(rimp::geometry::removeCollinearVertices(s, {1e-9, 1e-9}).size(), s.size() - 1);
  const auto kept = rimp::geometry::removeCollinearVertices(s, {1e-12, 0.0, 1e-12, true});
  EXPECT_EQ(kept.size(), s.size() - 1);  // (0, 2.5) goes on straight to (0, 0); the spike tip stays
  EXPECT_TRUE(std::any_of(kept.begin(), kept.end(), [](const auto& v) { return v.y() > 2.9; }));
}

// The disk the ray casts and clearance queries prune with: it holds every vertex, and its
// bound (distance to the centre less the radius) never exceeds the polygon's true distance,
// for points inside and outside, on a convex and a non-convex polygon.
TEST(Polygon, EnclosingDiskBoundsTheDistanceToThePolygonFromBelow) {
  const std::vector<Polygon> polygons = {{{1, 1}, {4, 1.5}, {3.5, 4}, {1.2, 3}},
                                         {{0, 0}, {6, 0}, {6, 1}, {1, 1}, {1, 5}, {0, 5}}};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-4.0, 10.0);
  for (const auto& polygon : polygons) {
    const Disk d = enclosingDisk(polygon);
    for (const auto& v : polygon) EXPECT_LT((v - d.center).norm(), d.radius);
    for (int i = 0; i < 2000; ++i) {
      const Vec2 p{u(rng), u(rng)};
      EXPECT_LE((p - d.center).norm() - d.radius, signedDistance(polygon, p)) << p.transpose();
    }
  }
}

// contains() tests the distance to an edge only near its box; the answers must be those of
// testing every edge's distance (the rule as first written, here), on the boundary too.
TEST(Polygon, ContainsAnswersAsTheEdgeByEdgeDistanceTestDoes) {
  const auto reference = [](const Polygon& polygon, const Vec2& point) {
    const std::size_t n = polygon.size();
    if (n < 3) return false;
    bool inside = false;
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const Vec2& a = polygon[i];
      const Vec2& b = polygon[j];
      if (distanceToSegment(a, b, point) < 1e-12) return true;
      if ((a.y() > point.y()) != (b.y() > point.y())) {
        const double x = (b.x() - a.x()) * (point.y() - a.y()) / (b.y() - a.y()) + a.x();
        if (point.x() < x) inside = !inside;
      }
    }
    return inside;
  };
  Polygon ring;  // a scan-like 360-gon
  for (int k = 0; k < 360; ++k) {
    const double a = 2.0 * M_PI * k / 360.0;
    ring.emplace_back((2.0 + std::sin(5.0 * a)) * std::cos(a), (2.0 + std::sin(5.0 * a)) * std::sin(a));
  }
  const std::vector<Polygon> polygons = {{{0, 0}, {6, 0}, {6, 1}, {1, 1}, {1, 5}, {0, 5}}, ring};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-4.0, 7.0), t(0.0, 1.0), tiny(-2e-12, 2e-12);
  int on_boundary = 0;
  for (const auto& polygon : polygons) {
    for (int i = 0; i < 3000; ++i) {
      Vec2 p{u(rng), u(rng)};
      if (i % 3 == 1) {  // on an edge, or within a hair of it
        const std::size_t e = rng() % polygon.size();
        p = polygon[e] + t(rng) * (polygon[(e + 1) % polygon.size()] - polygon[e]) + Vec2(tiny(rng), tiny(rng));
      } else if (i % 3 == 2) {
        p = polygon[rng() % polygon.size()];
      }
      const bool expected = reference(polygon, p);
      EXPECT_EQ(contains(polygon, p), expected) << p.transpose();
      on_boundary += i % 3 != 0 && expected;
    }
  }
  EXPECT_GT(on_boundary, 1000);
}
