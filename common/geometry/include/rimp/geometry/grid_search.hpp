// Searches over a square grid of cell centres, the grid searches of rimp: breadth-first
// (4-connected; Fix mode's corridors and grid distances) and cheapest-path (8-connected, a
// per-cell cost; the executor's guide paths, which prefer clearance). Which cells are free, and
// what a cell costs, is the caller's, evaluated lazily (once per cell).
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

/// What a search found: per cell the grid distance from the start [m] (breadth-first) or the
/// path cost (cheapest path; infinity where not reached), and the parent cell (-1 at the start,
/// -2 where not reached).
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

/// Cheapest 8-connected path (A* with the straight distance as bound) from the cell holding `from` to the cell holding `goal`.
/// `cost(c)` is the cost per metre of the cell centred at c: >= 1 where free, infinity where the
/// cell is not to be entered (lethal). A move costs its length times the mean of its two cells'
/// costs; a diagonal move needs both cells it passes between to be free (no corner cutting). The
/// start and goal cells are always entered (at cost 1 when lethal: the body may touch what it
/// is next to). Ties are broken by the order +x, -x, +y, -y, then the diagonals.
GridSearchResult gridCheapestPath(const GridSpec& grid, const Vec2& from, const std::function<double(const Vec2&)>& cost,
                                  const Vec2& goal);

/// Inflation (Nav2's inflation layer, as a cost per metre of path): a cell whose clearance
/// exceeds the lethal clearance by `beyond` [m] costs 1 + weight at the lethal clearance,
/// decaying as exp(-decay beyond) (shifted and scaled to reach 1 at `radius`, so the cost is
/// continuous), and 1 from `radius` on. Strictly decreasing in the clearance inside `radius`,
/// so a cheapest path through a gap keeps to its middle.
struct InflationCost {
  double weight{10.0};  ///< extra cost per metre at the lethal clearance
  double decay{4.0};    ///< [1/m]
  double radius{0.6};   ///< [m] beyond the lethal clearance
  /// Cost per metre at `beyond` >= 0 metres past the lethal clearance (negative: infinity).
  double at(double beyond) const;
};

}  // namespace rimp::geometry
