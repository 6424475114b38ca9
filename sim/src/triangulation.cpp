#include "rimp/sim/triangulation.hpp"

#include "rimp/geometry/triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rimp::sim {

using geometry::Polygon;
using geometry::Vec2;

std::vector<Triangle> triangulate(const Polygon& input) {
  Polygon polygon = geometry::counterClockwise(input);
  double scale = 1.0;
  for (const auto& v : polygon) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  // Tolerance for "zero" doubled areas, relative to the scene size.
  const double eps = 1e-12 * scale * scale;

  // Drop repeated and collinear vertices: they would make zero-area ears. A collinear vertex
  // where the boundary goes back (a spike) is kept: the polygon is not simple then.
  polygon = geometry::removeCollinearVertices(polygon, {1e-12 * scale, 0.0, eps, true});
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
