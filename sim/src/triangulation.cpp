#include "rimp/sim/triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rimp::sim {
namespace {

using geometry::Polygon;
using geometry::Vec2;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Twice the signed area of (a, b, c); positive for a left turn.
double turn(const Vec2& a, const Vec2& b, const Vec2& c) { return cross(b - a, c - b); }

// Closed point-in-triangle test for a counter-clockwise triangle (points on an edge count as
// inside, so a reflex vertex touching a candidate ear's edge blocks it).
bool inTriangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c, double eps) {
  return cross(b - a, p - a) >= -eps && cross(c - b, p - b) >= -eps && cross(a - c, p - c) >= -eps;
}

}  // namespace

std::vector<Triangle> triangulate(const Polygon& input) {
  Polygon polygon = geometry::counterClockwise(input);
  double scale = 1.0;
  for (const auto& v : polygon) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  // Tolerance for "zero" doubled areas, relative to the scene size.
  const double eps = 1e-12 * scale * scale;

  // Drop repeated and collinear vertices: they would make zero-area ears.
  bool changed = true;
  while (changed && polygon.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < polygon.size() && polygon.size() >= 3; ++i) {
      const std::size_t n = polygon.size();
      const Vec2& a = polygon[(i + n - 1) % n];
      const Vec2& b = polygon[i];
      const Vec2& c = polygon[(i + 1) % n];
      const bool repeated = (b - a).norm() <= 1e-12 * scale;
      // Collinear and going straight on (a spike going back would be a non-simple polygon).
      const bool straight = std::abs(turn(a, b, c)) <= eps && (b - a).dot(c - b) > 0.0;
      if (repeated || straight) {
        polygon.erase(polygon.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  if (polygon.size() < 3 || std::abs(geometry::signedArea(polygon)) <= eps)
    throw std::invalid_argument("triangulate: polygon has fewer than 3 distinct non-collinear vertices");

  std::vector<std::size_t> index(polygon.size());
  for (std::size_t i = 0; i < index.size(); ++i) index[i] = i;
  std::vector<Triangle> triangles;
  triangles.reserve(polygon.size() - 2);

  std::size_t i = 0;
  std::size_t since_last_ear = 0;
  while (index.size() > 3) {
    const std::size_t n = index.size();
    const std::size_t ia = index[(i + n - 1) % n];
    const std::size_t ib = index[i % n];
    const std::size_t ic = index[(i + 1) % n];
    const Vec2& a = polygon[ia];
    const Vec2& b = polygon[ib];
    const Vec2& c = polygon[ic];
    bool ear = turn(a, b, c) > eps;  // convex vertex
    if (ear) {
      for (std::size_t j = 0; j < n && ear; ++j) {
        const std::size_t k = index[j];
        if (k == ia || k == ib || k == ic) continue;
        const Vec2& p = polygon[k];
        // A vertex coinciding with a corner of the ear (polygon touching itself) blocks too.
        if (inTriangle(p, a, b, c, eps)) ear = false;
      }
    }
    if (ear) {
      triangles.push_back({a, b, c});
      index.erase(index.begin() + static_cast<std::ptrdiff_t>(i % n));
      since_last_ear = 0;
      if (i >= index.size()) i = 0;
      continue;
    }
    i = (i + 1) % n;
    if (++since_last_ear > n)
      throw std::invalid_argument("triangulate: polygon is not simple (no ear among " +
                                  std::to_string(n) + " remaining vertices, near " +
                                  geometry::toString(b) + ")");
  }
  const Vec2& a = polygon[index[0]];
  const Vec2& b = polygon[index[1]];
  const Vec2& c = polygon[index[2]];
  if (turn(a, b, c) <= eps)
    throw std::invalid_argument("triangulate: polygon is not simple (last triangle near " +
                                geometry::toString(b) + " is degenerate or clockwise)");
  triangles.push_back({a, b, c});
  return triangles;
}

}  // namespace rimp::sim
