// Test support: seeded random worlds for the reactive controller's property tests and the
// benchmark (non-convex familiar polygons, separated unknown disks, start and goal).
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <random>
#include <vector>

namespace rimp::reactive::testing {

using geometry::Disk;
using geometry::Polygon;
using geometry::Vec2;

/// A simple star-shaped (usually non-convex) polygon, CCW, with n vertices at radii in
/// [r_min, r_max] around `center`.
Polygon randomStarPolygon(std::mt19937_64& rng, const Vec2& center, double r_min, double r_max,
                          int n);

struct RandomWorld {
  double size{10.0};  ///< workspace is [0, size]^2
  Polygon workspace;
  double radius{0.25};            ///< robot body radius
  std::vector<Polygon> familiar;  ///< non-convex, well separated
  std::vector<Disk> unknown;      ///< convex unknown obstacles, separated from the rest
  geometry::Pose2 start;
  Vec2 goal{0.0, 0.0};
};

/// `familiar_count` polygons (each within a circle of radius <= 1.4, centres separated so the
/// dilated polygons keep >= 0.8 m between them and from the walls), no disks.
/// The first `wall_count` of them are centred on a wall (they cross it: purged into the wall).
RandomWorld randomFamiliarWorld(std::mt19937_64& rng, int familiar_count, double size = 10.0,
                                int wall_count = 0);

/// Adds `unknown_count` disks and a start pose and goal, all with clearance from everything.
void addUnknownDisksStartAndGoal(std::mt19937_64& rng, RandomWorld& world, int unknown_count);

}  // namespace rimp::reactive::testing
