// Breadth-first search over a square grid of cell centres (4-connected), the one grid search of
// rimp: the executor's corridors (Fix mode), carry and approach guide paths and grid distances
// all use it. Which cells are free is the caller's predicate, evaluated lazily (once per cell).
#pragma once

#include "rimp/geometry/polygon.hpp"

#include <functional>
#include <optional>
#include <utility>
#include <vector>

namespace rimp::geometry {

/// A grid of nx x ny square cells of side `cell` whose lower-left corner is `origin`.
struct GridSpec {
  Vec2 origin{0.0, 0.0};
  double cell{0.1};
  long nx{0};
  long ny{0};

  /// The grid covering the polygon's bounding box. Throws std::invalid_argument for cell <= 0.
  static GridSpec covering(const Polygon& polygon, double cell);
  Vec2 centre(long ix, long iy) const;
  /// The cell holding p, clamped to the grid.
  std::pair<long, long> index(const Vec2& p) const;
  long linear(long ix, long iy) const { return iy * nx + ix; }
};

/// What a search found: per cell the grid distance from the start [m] (infinity where not
/// reached) and the parent cell (-1 at the start, -2 where not reached).
struct GridSearchResult {
  GridSpec grid;
  std::vector<double> distance;
  std::vector<long> parent;
  bool reached_goal{false};

  /// Grid distance from the start to the cell holding p (infinity when unreachable).
  double distanceAt(const Vec2& p) const;
  /// Cell centres from the start cell to the goal cell; empty unless reached_goal.
  std::vector<Vec2> path() const;
  long goal_cell{-1};
};

/// 4-connected breadth-first search from the cell holding `from` over cells whose centre is
/// `free`. The start cell is always entered; with a goal, its cell too (both may touch what the
/// body is next to), and the search stops there. Neighbours are expanded +x, -x, +y, -y.
GridSearchResult gridBreadthFirst(const GridSpec& grid, const Vec2& from, const std::function<bool(const Vec2&)>& free,
                                  const std::optional<Vec2>& goal = std::nullopt);

}  // namespace rimp::geometry
