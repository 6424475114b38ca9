#include "rimp/geometry/triangulation.hpp"

#include <algorithm>
#include <stdexcept>

namespace rimp::geometry {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
double turn(const Vec2& a, const Vec2& b, const Vec2& c) { return cross(b - a, c - b); }

bool inTriangleClosed(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c, double tol) {
  return turn(a, b, p) >= -tol && turn(b, c, p) >= -tol && turn(c, a, p) >= -tol;
}

double scaleOf(const Polygon& poly) {
  const auto [lo, hi] = boundingBox(poly);
  return std::max(1e-12, (hi - lo).norm());
}

}  // namespace

std::vector<std::array<int, 3>> earClipping(const Polygon& polygon) {
  const int n = static_cast<int>(polygon.size());
  if (n < 3) throw std::invalid_argument("earClipping: fewer than 3 vertices");
  if (geometry::signedArea(polygon) <= 0.0) {
    throw std::invalid_argument("earClipping: polygon is not counter-clockwise");
  }
  const double tol = 1e-12 * scaleOf(polygon) * scaleOf(polygon);
  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = i;
  std::vector<std::array<int, 3>> tris;
  tris.reserve(n - 2);
  while (idx.size() > 3) {
    const int m = static_cast<int>(idx.size());
    // Prefer the ear with the largest smallest angle proxy (fatter triangles decompose
    // better); a full scan per ear keeps it O(n^3), fine for obstacle polygons.
    int best = -1;
    double best_quality = -1.0;
    for (int k = 0; k < m; ++k) {
      const Vec2& a = polygon[idx[(k + m - 1) % m]];
      const Vec2& b = polygon[idx[k]];
      const Vec2& c = polygon[idx[(k + 1) % m]];
      const double t = turn(a, b, c);
      if (t <= tol) continue;  // reflex or flat: not an ear tip
      bool empty = true;
      for (int q = 0; q < m && empty; ++q) {
        if (q == k || q == (k + m - 1) % m || q == (k + 1) % m) continue;
        const Vec2& p = polygon[idx[q]];
        if (p == a || p == b || p == c) continue;
        if (inTriangleClosed(p, a, b, c, tol)) empty = false;
      }
      if (!empty) continue;
      const double quality = t / ((b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm());
      if (quality > best_quality) { best_quality = quality; best = k; }
    }
    if (best < 0) {
      throw std::invalid_argument("earClipping: no ear found; the polygon is not simple");
    }
    tris.push_back({idx[(best + m - 1) % m], idx[best], idx[(best + 1) % m]});
    idx.erase(idx.begin() + best);
  }
  tris.push_back({idx[0], idx[1], idx[2]});
  return tris;
}

}  // namespace rimp::geometry
