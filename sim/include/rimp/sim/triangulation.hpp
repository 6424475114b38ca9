// Ear-clipping triangulation of a simple polygon.
//
// The simulator feeds FCL convex pieces only (GJK needs convex shapes): a non-convex known or
// recognizable polygon is split into triangles here, each extruded to a prism.
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <array>
#include <vector>

namespace rimp::sim {

using Triangle = std::array<geometry::Vec2, 3>;

/// Triangulates a simple polygon (either orientation) by ear clipping (Meisters' two-ears
/// theorem: every simple polygon with more than three vertices has an ear to cut). Collinear and
/// repeated vertices are dropped first. Returns counter-clockwise triangles whose areas sum to the
/// polygon's area. Throws std::invalid_argument when the polygon has fewer than three distinct
/// non-collinear vertices or is not simple (no ear can be found).
std::vector<Triangle> triangulate(const geometry::Polygon& polygon);

}  // namespace rimp::sim
