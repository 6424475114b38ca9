// Mapped-space preprocessing of the familiar polygons (reactive.md §2): dilation by the body
// radius (Boost.Geometry buffer strategies), union of overlapping ones, simplification,
// clipping to the workspace. Also the convex-polygon helpers the tree construction needs.
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <vector>

namespace rimp::reactive {

using geometry::Polygon;
using geometry::Vec2;

/// Join used when dilating the familiar polygons by the body radius. Miter keeps the polygon
/// polygonal (few pieces) and contains the round dilation, so it is conservative.
enum class DilationJoin { kMiter, kRound };

struct PreprocessParams {
  DilationJoin join{DilationJoin::kMiter};
  double miter_limit{5.0};          ///< miter length cap, in multiples of the distance
  int points_per_circle{64};        ///< round joins: >= 16 segments a quarter circle
  double simplify_tolerance{1e-3};  ///< Douglas–Peucker tolerance [m]
};

/// One obstacle of the mapped space: simple, counter-clockwise, inside the workspace.
struct MappedObstacle {
  Polygon polygon;
  bool touches_boundary{false};  ///< it was clipped by, or lies along, the workspace boundary
};

/// Dilates every familiar polygon by `radius`, merges overlapping ones (holes of a merged
/// obstacle are filled: the robot cannot reach them), simplifies and clips to the (convex)
/// workspace. Throws std::invalid_argument for a malformed workspace or polygon.
std::vector<MappedObstacle> preprocessFamiliarPolygons(const Polygon& workspace,
                                                       const std::vector<Polygon>& familiar,
                                                       double radius,
                                                       const PreprocessParams& params);

/// Outer boundary of a polygon dilated by `distance` (CCW, not closed).
Polygon dilatePolygon(const Polygon& polygon, double distance, DilationJoin join,
                      int points_per_circle, double miter_limit = 5.0);

/// Intersection of a polygon with a convex polygon (counter-clockwise).
Polygon clipByConvex(const Polygon& polygon, const Polygon& convex);

/// Euclidean distance between two polygons' regions (0 when they overlap or touch).
double polygonDistance(const Polygon& a, const Polygon& b);

/// True when the polygon is convex (no reflex turn beyond `tolerance`), counter-clockwise.
bool isConvexCcw(const Polygon& polygon, double tolerance = 1e-12);

}  // namespace rimp::reactive
