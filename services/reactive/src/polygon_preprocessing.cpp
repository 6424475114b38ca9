#include "rimp/reactive/polygon_preprocessing.hpp"

#include "rimp/reactive/convex_decomposition.hpp"

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rimp::reactive {
namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint, /*clockwise=*/false, /*closed=*/true>;
using BMulti = bg::model::multi_polygon<BPolygon>;

BPolygon toBoost(const Polygon& p) {
  BPolygon out;
  for (const Vec2& v : p) out.outer().emplace_back(v.x(), v.y());
  if (!p.empty()) out.outer().emplace_back(p.front().x(), p.front().y());
  bg::correct(out);
  return out;
}

Polygon fromRing(const BPolygon::ring_type& ring) {
  Polygon out;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) out.emplace_back(ring[i].x(), ring[i].y());
  return geometry::counterClockwise(out);
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// True when the segment [a, b] lies on the boundary of the convex polygon w.
bool onConvexBoundary(const Vec2& a, const Vec2& b, const Polygon& w, double tol) {
  for (std::size_t i = 0; i < w.size(); ++i) {
    const Vec2& p = w[i];
    const Vec2& q = w[(i + 1) % w.size()];
    if (geometry::distanceToSegment(p, q, a) <= tol && geometry::distanceToSegment(p, q, b) <= tol) {
      return true;
    }
  }
  return false;
}

}  // namespace

bool isConvexCcw(const Polygon& polygon, double tolerance) {
  const std::size_t n = polygon.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    const Vec2& c = polygon[(i + 2) % n];
    if (cross(b - a, c - b) < -tolerance) return false;
  }
  return geometry::signedArea(polygon) > 0.0;
}

Polygon dilatePolygon(const Polygon& polygon, double distance, DilationJoin join,
                      int points_per_circle, double miter_limit) {
  BMulti result;
  const BPolygon in = toBoost(polygon);
  bg::strategy::buffer::distance_symmetric<double> dist(distance);
  bg::strategy::buffer::side_straight side;
  bg::strategy::buffer::end_flat end;
  bg::strategy::buffer::point_circle circle(points_per_circle);
  if (join == DilationJoin::kMiter) {
    bg::buffer(in, result, dist, side, bg::strategy::buffer::join_miter(miter_limit), end, circle);
  } else {
    bg::buffer(in, result, dist, side, bg::strategy::buffer::join_round(points_per_circle), end,
               circle);
  }
  if (result.empty()) return {};
  // A dilation of a simple polygon is connected; keep the largest part if rounding split it.
  const auto largest = std::max_element(result.begin(), result.end(), [](const auto& a, const auto& b) {
    return bg::area(a) < bg::area(b);
  });
  return fromRing(largest->outer());
}

Polygon clipByConvex(const Polygon& polygon, const Polygon& convex) {
  Polygon out = polygon;
  for (std::size_t i = 0; i < convex.size() && out.size() >= 3; ++i) {
    const Vec2& a = convex[i];
    const Vec2 e = convex[(i + 1) % convex.size()] - a;
    out = geometry::clipHalfPlane(out, a, Vec2(-e.y(), e.x()));
  }
  return out;
}

double polygonDistance(const Polygon& a, const Polygon& b) {
  return bg::distance(toBoost(a), toBoost(b));
}

std::vector<MappedObstacle> preprocessFamiliarPolygons(const Polygon& workspace,
                                                       const std::vector<Polygon>& familiar,
                                                       double radius,
                                                       const PreprocessParams& params) {
  if (!geometry::isSimple(workspace) || !isConvexCcw(geometry::counterClockwise(workspace), 1e-9)) {
    throw std::invalid_argument(
        "preprocessFamiliarPolygons: the workspace must be a simple convex polygon (walls that "
        "bend it are given as familiar polygons touching the boundary)");
  }
  if (!(radius >= 0.0)) {
    throw std::invalid_argument("preprocessFamiliarPolygons: negative body radius");
  }
  if (params.points_per_circle < 64) {
    throw std::invalid_argument("preprocessFamiliarPolygons: points_per_circle must be >= 64 "
                                "(16 segments a quarter circle)");
  }
  const Polygon ws = geometry::counterClockwise(workspace);
  BMulti merged;
  for (std::size_t i = 0; i < familiar.size(); ++i) {
    const Polygon p = geometry::counterClockwise(familiar[i]);
    if (!geometry::isSimple(p)) {
      std::ostringstream why;
      why << "preprocessFamiliarPolygons: familiar polygon " << i << " (first vertex "
          << geometry::toString(p.empty() ? Vec2::Zero() : p.front()) << ") is not simple";
      throw std::invalid_argument(why.str());
    }
    const Polygon dilated =
        radius > 0.0 ? dilatePolygon(p, radius, params.join, params.points_per_circle, params.miter_limit) : p;
    BMulti next;
    bg::union_(merged, toBoost(dilated), next);
    merged = std::move(next);
  }
  const BPolygon bws = toBoost(ws);
  const double tol = 1e-9 * std::max(1.0, (geometry::boundingBox(ws).second - geometry::boundingBox(ws).first).norm());
  std::vector<MappedObstacle> out;
  for (const BPolygon& part : merged) {
    BPolygon filled;
    filled.outer() = part.outer();  // holes filled: unreachable pockets become obstacle
    BPolygon simple;
    bg::simplify(filled, simple, params.simplify_tolerance);
    if (bg::area(simple) <= 0.0) simple = filled;
    BMulti clipped;
    bg::intersection(simple, bws, clipped);
    const bool inside = bg::within(simple, bws);
    for (const BPolygon& c : clipped) {
      MappedObstacle ob;
      // Boost's robust intersection leaves boundary vertices ~1e-7 off the wall: snap them.
      Polygon ring = fromRing(c.outer());
      for (Vec2& v : ring) {
        for (std::size_t e = 0; e < ws.size(); ++e) {
          const Vec2& a = ws[e];
          const Vec2& b = ws[(e + 1) % ws.size()];
          if (geometry::distanceToSegment(a, b, v) < 1e-5) v = geometry::closestPointOnSegment(a, b, v);
        }
      }
      ob.polygon = geometry::removeCollinearVertices(ring, {1e-9, 1e-9});
      if (ob.polygon.size() < 3 || geometry::signedArea(ob.polygon) <= tol) continue;
      ob.touches_boundary = false;
      if (!inside) {
        for (std::size_t k = 0; k < ob.polygon.size(); ++k) {
          const Vec2& a = ob.polygon[k];
          const Vec2& b = ob.polygon[(k + 1) % ob.polygon.size()];
          if ((b - a).norm() > 1e-6 && onConvexBoundary(a, b, ws, 1e-7)) ob.touches_boundary = true;
        }
      }
      out.push_back(std::move(ob));
    }
  }
  return out;
}

}  // namespace rimp::reactive
