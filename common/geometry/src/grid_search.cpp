#include "rimp/geometry/grid_search.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <queue>
#include <stdexcept>

namespace rimp::geometry {

GridSpec GridSpec::covering(const Polygon& polygon, double cell) {
  if (!(cell > 0.0)) throw std::invalid_argument("GridSpec: cell size must be > 0");
  const auto box = boundingBox(polygon);
  GridSpec g;
  g.origin = box.first;
  g.cell = cell;
  g.nx = std::max(1L, static_cast<long>(std::ceil((box.second.x() - box.first.x()) / cell)));
  g.ny = std::max(1L, static_cast<long>(std::ceil((box.second.y() - box.first.y()) / cell)));
  return g;
}

Vec2 GridSpec::centre(long ix, long iy) const {
  return {origin.x() + (static_cast<double>(ix) + 0.5) * cell, origin.y() + (static_cast<double>(iy) + 0.5) * cell};
}

std::pair<long, long> GridSpec::index(const Vec2& p) const {
  return {std::clamp(static_cast<long>((p.x() - origin.x()) / cell), 0L, nx - 1),
          std::clamp(static_cast<long>((p.y() - origin.y()) / cell), 0L, ny - 1)};
}

double GridSearchResult::distanceAt(const Vec2& p) const {
  const auto i = grid.index(p);
  return distance[static_cast<std::size_t>(grid.linear(i.first, i.second))];
}

std::vector<Vec2> GridSearchResult::path() const {
  std::vector<Vec2> out;
  if (!reached_goal) return out;
  for (long k = goal_cell; k >= 0; k = parent[static_cast<std::size_t>(k)]) out.push_back(grid.centre(k % grid.nx, k / grid.nx));
  std::reverse(out.begin(), out.end());
  return out;
}

GridSearchResult gridBreadthFirst(const GridSpec& grid, const Vec2& from, const std::function<bool(const Vec2&)>& free,
                                  const std::optional<Vec2>& goal) {
  const auto cells = static_cast<std::size_t>(grid.nx * grid.ny);
  GridSearchResult r;
  r.grid = grid;
  r.distance.assign(cells, std::numeric_limits<double>::infinity());
  r.parent.assign(cells, -2);
  std::vector<signed char> known(cells, -1);  // lazily evaluated free predicate
  auto isFree = [&](long ix, long iy) {
    auto& f = known[static_cast<std::size_t>(grid.linear(ix, iy))];
    if (f < 0) f = free(grid.centre(ix, iy)) ? 1 : 0;
    return f == 1;
  };
  const auto start = grid.index(from);
  long end = -1;
  if (goal) {
    const auto e = grid.index(*goal);
    end = grid.linear(e.first, e.second);
  }
  r.goal_cell = end;
  const long s = grid.linear(start.first, start.second);
  r.distance[static_cast<std::size_t>(s)] = 0.0;
  r.parent[static_cast<std::size_t>(s)] = -1;
  std::deque<std::pair<long, long>> queue{start};
  static const std::pair<long, long> kSteps[] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  while (!queue.empty()) {
    const auto c = queue.front();
    queue.pop_front();
    const long ci = grid.linear(c.first, c.second);
    if (ci == end) {
      r.reached_goal = true;
      break;
    }
    const double dc = r.distance[static_cast<std::size_t>(ci)];
    for (const auto& d : kSteps) {
      const long ix = c.first + d.first, iy = c.second + d.second;
      if (ix < 0 || iy < 0 || ix >= grid.nx || iy >= grid.ny) continue;
      const long k = grid.linear(ix, iy);
      if (r.parent[static_cast<std::size_t>(k)] != -2) continue;
      if (k != end && !isFree(ix, iy)) continue;
      r.parent[static_cast<std::size_t>(k)] = ci;
      r.distance[static_cast<std::size_t>(k)] = dc + grid.cell;
      queue.emplace_back(ix, iy);
    }
  }
  return r;
}

GridSearchResult gridCheapestPath(const GridSpec& grid, const Vec2& from, const std::function<double(const Vec2&)>& cost,
                                  const Vec2& goal) {
  const auto cells = static_cast<std::size_t>(grid.nx * grid.ny);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  GridSearchResult r;
  r.grid = grid;
  r.distance.assign(cells, kInf);
  r.parent.assign(cells, -2);
  std::vector<double> known(cells, -1.0);  // lazily evaluated cost per metre
  const auto start = grid.index(from);
  const auto e = grid.index(goal);
  const long s = grid.linear(start.first, start.second);
  const long end = grid.linear(e.first, e.second);
  auto costOf = [&](long ix, long iy) {
    const long k = grid.linear(ix, iy);
    auto& c = known[static_cast<std::size_t>(k)];
    if (c < 0.0) {
      c = cost(grid.centre(ix, iy));
      if (std::isnan(c) || c < 1.0) c = 1.0;
      if (std::isinf(c) && (k == s || k == end)) c = 1.0;
    }
    return c;
  };
  r.goal_cell = end;
  r.distance[static_cast<std::size_t>(s)] = 0.0;
  r.parent[static_cast<std::size_t>(s)] = -1;
  using Entry = std::pair<double, long>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  // A*: the straight distance to the goal cell is a consistent lower bound (every cell costs
  // at least 1 per metre), so the first time the goal is closed its path is the cheapest.
  const Vec2 target = grid.centre(e.first, e.second);
  auto bound = [&](long k) { return (grid.centre(k % grid.nx, k / grid.nx) - target).norm(); };
  open.emplace(bound(s), s);
  std::vector<char> closed(cells, 0);
  static const int kSteps[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  while (!open.empty()) {
    const long ci = open.top().second;
    open.pop();
    if (closed[static_cast<std::size_t>(ci)]) continue;
    const double dc = r.distance[static_cast<std::size_t>(ci)];
    closed[static_cast<std::size_t>(ci)] = 1;
    if (ci == end) {
      r.reached_goal = true;
      break;
    }
    const long cx = ci % grid.nx, cy = ci / grid.nx;
    const double here = costOf(cx, cy);
    for (const auto& d : kSteps) {
      const long ix = cx + d[0], iy = cy + d[1];
      if (ix < 0 || iy < 0 || ix >= grid.nx || iy >= grid.ny) continue;
      const long k = grid.linear(ix, iy);
      if (closed[static_cast<std::size_t>(k)]) continue;
      const double there = costOf(ix, iy);
      if (std::isinf(there)) continue;
      const bool diagonal = d[0] != 0 && d[1] != 0;
      if (diagonal && (std::isinf(costOf(cx + d[0], cy)) || std::isinf(costOf(cx, cy + d[1])))) continue;
      const double length = diagonal ? grid.cell * std::sqrt(2.0) : grid.cell;
      const double next = dc + length * 0.5 * (here + there);
      if (next < r.distance[static_cast<std::size_t>(k)]) {
        r.distance[static_cast<std::size_t>(k)] = next;
        r.parent[static_cast<std::size_t>(k)] = ci;
        open.emplace(next + bound(k), k);
      }
    }
  }
  return r;
}

double InflationCost::at(double beyond) const {
  if (!(beyond >= 0.0)) return std::numeric_limits<double>::infinity();
  if (beyond >= radius || !(radius > 0.0)) return 1.0;
  if (!(decay > 0.0)) return 1.0 + weight * (1.0 - beyond / radius);  // the limit decay -> 0: linear
  const double floor = std::exp(-decay * radius);
  return 1.0 + weight * (std::exp(-decay * beyond) - floor) / (1.0 - floor);
}

}  // namespace rimp::geometry
