#include "rimp/sim/triangulation.hpp"

#include "rimp/geometry/triangulation.hpp"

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

  std::vector<Triangle> triangles;
  try {
    for (const auto& t : geometry::earClipping(polygon))
      triangles.push_back({polygon[static_cast<std::size_t>(t[0])], polygon[static_cast<std::size_t>(t[1])],
                           polygon[static_cast<std::size_t>(t[2])]});
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("triangulate: polygon is not simple (") + e.what() + ")");
  }
  return triangles;
}

}  // namespace rimp::sim
