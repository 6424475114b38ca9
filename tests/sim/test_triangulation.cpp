#include "rimp/sim/triangulation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim_fixtures.hpp"

namespace rimp::sim {
namespace {

using geometry::Polygon;
using geometry::Vec2;

double totalArea(const std::vector<Triangle>& triangles) {
  double area = 0.0;
  for (const auto& t : triangles) area += geometry::signedArea({t[0], t[1], t[2]});
  return area;
}

TEST(Triangulation, LShapeGivesNMinusTwoCounterClockwiseTrianglesCoveringItsArea) {
  const Polygon l = test::lShape();
  const auto triangles = triangulate(l);
  ASSERT_EQ(triangles.size(), l.size() - 2);
  for (const auto& t : triangles) EXPECT_GT(geometry::signedArea({t[0], t[1], t[2]}), 0.0);
  EXPECT_NEAR(totalArea(triangles), geometry::signedArea(l), 1e-12);
  // No triangle covers the notch of the L (a point of its convex hull outside the polygon).
  const Vec2 notch(5.6, 3.6);
  for (const auto& t : triangles) EXPECT_FALSE(geometry::contains({t[0], t[1], t[2]}, notch));
}

TEST(Triangulation, ClockwiseInputIsTriangulatedCounterClockwise) {
  Polygon l = test::lShape();
  std::reverse(l.begin(), l.end());
  const auto triangles = triangulate(l);
  EXPECT_NEAR(totalArea(triangles), -geometry::signedArea(l), 1e-12);
}

TEST(Triangulation, CollinearAndRepeatedVerticesAreDropped) {
  const Polygon square = {{0, 0}, {1, 0}, {2, 0}, {2, 0}, {2, 2}, {0, 2}};
  const auto triangles = triangulate(square);
  EXPECT_EQ(triangles.size(), 2u);
  EXPECT_NEAR(totalArea(triangles), 4.0, 1e-12);
}

TEST(Triangulation, CombShapedPolygonIsCoveredExactly) {
  // A comb with 5 teeth: many reflex vertices.
  Polygon comb = {{0, 0}, {10, 0}, {10, 3}};
  for (int i = 4; i >= 0; --i) {
    comb.push_back({2.0 * i + 1.5, 3});
    comb.push_back({2.0 * i + 1.5, 1});
    comb.push_back({2.0 * i + 0.5, 1});
    comb.push_back({2.0 * i + 0.5, 3});
  }
  comb.push_back({0, 3});
  const auto triangles = triangulate(comb);
  EXPECT_EQ(triangles.size(), comb.size() - 2);
  EXPECT_NEAR(totalArea(triangles), geometry::signedArea(comb), 1e-9);
}

TEST(Triangulation, SelfIntersectingOrDegeneratePolygonIsRejected) {
  const Polygon bowtie = {{0, 0}, {2, 2}, {2, 0}, {0, 2}};
  EXPECT_THROW(triangulate(bowtie), std::invalid_argument);
  const Polygon line = {{0, 0}, {1, 0}, {2, 0}};
  EXPECT_THROW(triangulate(line), std::invalid_argument);
}

}  // namespace
}  // namespace rimp::sim
