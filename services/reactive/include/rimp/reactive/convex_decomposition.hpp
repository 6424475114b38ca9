// Convex decomposition of a simple polygon without Steiner points (reactive.md §2 step 2):
// ear-clipping triangulation (geometry::earClipping), then Hertel–Mehlhorn (drop every diagonal whose removal keeps
// both of its end vertices convex). At most 4x the optimal number of pieces.
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <array>
#include <vector>

namespace rimp::reactive {

/// Convex pieces as vertex-index lists (counter-clockwise) into `polygon`. Two pieces are
/// adjacent exactly when one has the consecutive indices (i, j) and the other (j, i).
std::vector<std::vector<int>> hertelMehlhorn(const geometry::Polygon& polygon);

}  // namespace rimp::reactive
