#include "rimp/reactive/convex_decomposition.hpp"

#include "rimp/geometry/triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rimp::reactive {
namespace {

using geometry::Polygon;
using geometry::Vec2;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
double turn(const Vec2& a, const Vec2& b, const Vec2& c) { return cross(b - a, c - b); }

double scaleOf(const Polygon& poly) {
  const auto [lo, hi] = geometry::boundingBox(poly);
  return std::max(1e-12, (hi - lo).norm());
}

}  // namespace

std::vector<std::vector<int>> hertelMehlhorn(const Polygon& polygon) {
  const int n = static_cast<int>(polygon.size());
  const double tol = 1e-9 * scaleOf(polygon) * scaleOf(polygon);
  std::vector<std::vector<int>> pieces;
  for (const auto& t : geometry::earClipping(polygon)) pieces.push_back({t[0], t[1], t[2]});
  auto isPolygonEdge = [n](int i, int j) { return (j - i + n) % n == 1 || (i - j + n) % n == 1; };
  auto findEdge = [](const std::vector<int>& piece, int i, int j) -> int {
    const int m = static_cast<int>(piece.size());
    for (int k = 0; k < m; ++k) {
      if (piece[k] == i && piece[(k + 1) % m] == j) return k;
    }
    return -1;
  };
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t a = 0; a < pieces.size() && !merged; ++a) {
      const int ma = static_cast<int>(pieces[a].size());
      for (int k = 0; k < ma && !merged; ++k) {
        const int i = pieces[a][k];
        const int j = pieces[a][(k + 1) % ma];
        if (isPolygonEdge(i, j)) continue;  // a diagonal shared with exactly one other piece
        for (std::size_t b = 0; b < pieces.size(); ++b) {
          if (b == a) continue;
          const int kb = findEdge(pieces[b], j, i);
          if (kb < 0) continue;
          // Splice: piece a from j around to i, then piece b from i around to j (exclusive).
          std::vector<int> m;
          const int mb = static_cast<int>(pieces[b].size());
          for (int s = 0; s < ma; ++s) m.push_back(pieces[a][(k + 1 + s) % ma]);  // j ... i
          for (int s = 2; s < mb; ++s) m.push_back(pieces[b][(kb + s) % mb]);     // after i ... before j
          const int mm = static_cast<int>(m.size());
          bool convex = true;
          for (int s = 0; s < mm && convex; ++s) {
            const Vec2& p0 = polygon[m[(s + mm - 1) % mm]];
            const Vec2& p1 = polygon[m[s]];
            const Vec2& p2 = polygon[m[(s + 1) % mm]];
            if (turn(p0, p1, p2) <= tol) convex = false;  // no reflex and no flat vertex
          }
          if (convex) {
            pieces[a] = std::move(m);
            pieces.erase(pieces.begin() + static_cast<long>(b));
            merged = true;
          }
          break;
        }
      }
    }
  }
  return pieces;
}

}  // namespace rimp::reactive
