// Ear-clipping triangulation of a simple polygon (Meisters' two-ears theorem: every simple
// polygon with more than three vertices has an ear to cut). Shared by the simulator (FCL takes
// convex pieces) and the reactive controller's convex decomposition (reactive.md §2 step 2).
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <array>
#include <vector>

namespace rimp::geometry {

/// Triangles as vertex indices into `polygon` (simple, counter-clockwise, no repeated or
/// collinear vertices), each counter-clockwise; of the ears available the fattest is cut first
/// (fatter triangles decompose better). Throws std::invalid_argument when the polygon is not
/// counter-clockwise or not simple (no ear left to cut).
std::vector<std::array<int, 3>> earClipping(const Polygon& polygon);

}  // namespace rimp::geometry
