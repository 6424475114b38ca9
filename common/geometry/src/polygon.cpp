#include "rimp/geometry/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rimp::geometry {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Orientation of the triple (a, b, c) with a tolerance scaled to the segment lengths, so that
// nearly collinear vertices of metre-scale scenes are treated as collinear.
int orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double value = cross(b - a, c - a);
  const double scale = std::max({1.0, (b - a).squaredNorm(), (c - a).squaredNorm()});
  if (std::abs(value) <= 1e-12 * scale) return 0;
  return value > 0.0 ? 1 : -1;
}

bool onSegment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return std::min(a.x(), b.x()) - 1e-12 <= p.x() && p.x() <= std::max(a.x(), b.x()) + 1e-12 &&
         std::min(a.y(), b.y()) - 1e-12 <= p.y() && p.y() <= std::max(a.y(), b.y()) + 1e-12;
}

}  // namespace

double signedArea(const Polygon& polygon) {
  double area = 0.0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) area += cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * area;
}

Polygon counterClockwise(Polygon polygon) {
  if (signedArea(polygon) < 0.0) std::reverse(polygon.begin(), polygon.end());
  return polygon;
}

Vec2 centroid(const Polygon& polygon) {
  const double area = signedArea(polygon);
  if (polygon.empty()) return Vec2::Zero();
  if (std::abs(area) < 1e-15) {
    Vec2 mean = Vec2::Zero();
    for (const auto& v : polygon) mean += v;
    return mean / static_cast<double>(polygon.size());
  }
  Vec2 c = Vec2::Zero();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = polygon[i];
    const Vec2& q = polygon[(i + 1) % n];
    c += (p + q) * cross(p, q);
  }
  return c / (6.0 * area);
}

bool segmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = orientation(a, b, c);
  const int o2 = orientation(a, b, d);
  const int o3 = orientation(c, d, a);
  const int o4 = orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && onSegment(a, b, c)) return true;
  if (o2 == 0 && onSegment(a, b, d)) return true;
  if (o3 == 0 && onSegment(c, d, a)) return true;
  if (o4 == 0 && onSegment(c, d, b)) return true;
  return false;
}

bool isSimple(const Polygon& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return false;
  if (std::abs(signedArea(polygon)) < 1e-12) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if ((polygon[i] - polygon[(i + 1) % n]).norm() < 1e-12) return false;  // repeated vertex
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool adjacent = (j == i + 1) || (i == 0 && j == n - 1);
      const Vec2& c = polygon[j];
      const Vec2& d = polygon[(j + 1) % n];
      if (adjacent) {
        // Adjacent edges may only share their common vertex: reject folding back onto itself.
        const Vec2& shared = (j == i + 1) ? b : a;
        const Vec2& e1 = (j == i + 1) ? a : b;
        const Vec2& e2 = (j == i + 1) ? d : c;
        if (orientation(e1, shared, e2) == 0 && (e1 - shared).dot(e2 - shared) > 0.0) return false;
        continue;
      }
      if (segmentsIntersect(a, b, c, d)) return false;
    }
  }
  return true;
}

bool isStrictlyConvex(const Polygon& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3 || !isSimple(polygon)) return false;
  int sign = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int o = orientation(polygon[i], polygon[(i + 1) % n], polygon[(i + 2) % n]);
    if (o == 0) return false;
    if (sign == 0) sign = o;
    if (o != sign) return false;
  }
  return true;
}

Polygon convexHull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return Polygon(pts.begin(), pts.end());
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vec2> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 1e-12) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 1e-12) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return Polygon(h.begin(), h.end());
}

std::vector<Polygon> hullPockets(const Polygon& polygon) {
  const Polygon p = counterClockwise(polygon);
  const std::size_t n = p.size();
  std::vector<Polygon> pockets;
  if (n < 4) return pockets;
  // The hull's vertices are polygon vertices, met in the same cyclic order along a simple
  // polygon; between two consecutive ones the polygon's chain and the hull edge bound a pocket.
  const Polygon hull = convexHull(std::vector<Vec2>(p.begin(), p.end()));
  std::vector<std::size_t> at;
  for (const Vec2& h : hull) {
    for (std::size_t i = 0; i < n; ++i) {
      if (p[i] == h) {
        at.push_back(i);
        break;
      }
    }
  }
  std::sort(at.begin(), at.end());
  for (std::size_t k = 0; k < at.size(); ++k) {
    const std::size_t i = at[k];
    const std::size_t j = at[(k + 1) % at.size()];
    Polygon chain;
    for (std::size_t m = i;; m = (m + 1) % n) {
      chain.push_back(p[m]);
      if (m == j) break;
    }
    if (chain.size() >= 3 && std::abs(signedArea(chain)) > 1e-12) pockets.push_back(counterClockwise(chain));
  }
  return pockets;
}

bool contains(const Polygon& polygon, const Vec2& point) {
  const std::size_t n = polygon.size();
  if (n < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[j];
    // On the boundary (within 1e-12): only a point inside the edge's box, widened well beyond
    // rounding, can be; the box test spares the distance for the other edges (the controller
    // asks this of 360-vertex polygons many times a step, issue 14). Same answers.
    constexpr double kNear = 4e-12;
    const bool near_edge = !(point.x() < std::min(a.x(), b.x()) - kNear || point.x() > std::max(a.x(), b.x()) + kNear ||
                             point.y() < std::min(a.y(), b.y()) - kNear || point.y() > std::max(a.y(), b.y()) + kNear);
    if (near_edge && distanceToSegment(a, b, point) < 1e-12) return true;
    if ((a.y() > point.y()) != (b.y() > point.y())) {
      const double x = (b.x() - a.x()) * (point.y() - a.y()) / (b.y() - a.y()) + a.x();
      if (point.x() < x) inside = !inside;
    }
  }
  return inside;
}

Vec2 closestPointOnSegment(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

double distanceToSegment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return (p - closestPointOnSegment(a, b, p)).norm();
}

double distanceToBoundary(const Polygon& polygon, const Vec2& point) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i)
    best = std::min(best, distanceToSegment(polygon[i], polygon[(i + 1) % n], point));
  return best;
}

double signedDistance(const Polygon& polygon, const Vec2& point) {
  const double d = distanceToBoundary(polygon, point);
  return contains(polygon, point) ? -d : d;
}

double segmentDistance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  if (segmentsIntersect(a, b, c, d)) return 0.0;
  return std::min({distanceToSegment(c, d, a), distanceToSegment(c, d, b),
                   distanceToSegment(a, b, c), distanceToSegment(a, b, d)});
}

double segmentPolygonDistance(const Vec2& a, const Vec2& b, const Polygon& polygon) {
  if (contains(polygon, a) || contains(polygon, b)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i)
    best = std::min(best, segmentDistance(a, b, polygon[i], polygon[(i + 1) % n]));
  return best;
}

std::optional<double> rayPolygonIntersection(const Vec2& origin, const Vec2& direction,
                                             const Polygon& polygon) {
  std::optional<double> best;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2 e = polygon[(i + 1) % n] - a;
    const double denom = cross(direction, e);
    if (std::abs(denom) < 1e-15) continue;  // parallel: grazing rays are treated as misses
    const Vec2 w = a - origin;
    const double t = cross(w, e) / denom;
    const double s = cross(w, direction) / denom;
    if (t >= 0.0 && s >= 0.0 && s <= 1.0 && (!best || t < *best)) best = t;
  }
  return best;
}

std::optional<double> rayDiskIntersection(const Vec2& origin, const Vec2& direction,
                                          const Disk& disk) {
  const Vec2 f = origin - disk.center;
  const double a = direction.squaredNorm();
  if (a <= 0.0) return std::nullopt;
  const double b = 2.0 * f.dot(direction);
  const double c = f.squaredNorm() - disk.radius * disk.radius;
  if (c <= 0.0) return 0.0;  // origin inside the disk
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return std::nullopt;
  const double t = (-b - std::sqrt(disc)) / (2.0 * a);
  if (t < 0.0) return std::nullopt;
  return t;
}

std::pair<Vec2, Vec2> boundingBox(const Polygon& polygon) {
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity());
  Vec2 hi = -lo;
  for (const auto& v : polygon) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo, hi};
}

Disk enclosingDisk(const Polygon& polygon) {
  const auto [lo, hi] = boundingBox(polygon);
  const Vec2 centre = 0.5 * (lo + hi);
  double r = 0.0;
  for (const auto& v : polygon) r = std::max(r, (v - centre).norm());
  return Disk{centre, r * (1.0 + 1e-9) + 1e-9};
}

double wrapAngle(double angle) {
  angle = std::fmod(angle + M_PI, 2.0 * M_PI);
  if (angle <= 0.0) angle += 2.0 * M_PI;
  return angle - M_PI;
}

std::string toString(const Vec2& point) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "(%.3f, %.3f)", point.x(), point.y());
  return buffer;
}

Polygon clipHalfPlane(const Polygon& polygon, const Vec2& a, const Vec2& n) {
  Polygon out;
  const std::size_t m = polygon.size();
  if (m == 0) return out;
  out.reserve(m + 4);
  // Each vertex's side is computed once and carried to the next edge (the same values as
  // computing it for both edges it belongs to: the controller clips 360-vertex polygons
  // several times a step, issue 14).
  const double s0 = (polygon[0] - a).dot(n);
  double sp = s0;
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2& p = polygon[i];
    const Vec2& q = polygon[(i + 1) % m];
    const double sq = i + 1 < m ? (q - a).dot(n) : s0;
    if (sp >= 0.0) out.push_back(p);
    if ((sp >= 0.0) != (sq >= 0.0)) out.push_back(p + (sp / (sp - sq)) * (q - p));
    sp = sq;
  }
  return out;
}

Polygon removeCollinearVertices(Polygon p, const CollinearTolerance& tol) {
  bool changed = true;
  while (changed && p.size() >= 3) {
    changed = false;
    for (std::size_t i = 0; i < p.size() && p.size() >= 3; ++i) {
      const std::size_t n = p.size();
      const Vec2& a = p[(i + n - 1) % n];
      const Vec2& b = p[i];
      const Vec2& c = p[(i + 1) % n];
      const Vec2 u = b - a, w = c - b;
      const double turn = u.x() * w.y() - u.y() * w.x();
      const double len = std::max(u.norm(), w.norm());
      const bool repeated = u.norm() <= tol.repeat;
      const bool straight = std::abs(turn) <= std::max(tol.relative_turn * len, tol.absolute_turn) &&
                            (!tol.keep_spikes || u.dot(w) > 0.0);
      if (repeated || straight) {
        p.erase(p.begin() + static_cast<std::ptrdiff_t>(i));
        changed = true;
        break;
      }
    }
  }
  return p;
}

}  // namespace rimp::geometry
