#include "rimp/reactive/local_free_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rimp::reactive {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

using geometry::clipHalfPlane;

Polygon dropDuplicates(const Polygon& poly, double tol) {
  Polygon out;
  for (const Vec2& p : poly) {
    if (out.empty() || (p - out.back()).norm() > tol) out.push_back(p);
  }
  while (out.size() > 1 && (out.front() - out.back()).norm() <= tol) out.pop_back();
  return out;
}

}  // namespace

void validateScan(const Scan& scan) {
  std::ostringstream why;
  if (scan.ranges.size() != scan.angles.size()) {
    why << "scan has " << scan.ranges.size() << " ranges but " << scan.angles.size() << " angles";
  } else if (scan.ranges.size() < 3) {
    why << "scan has " << scan.ranges.size() << " rays; at least 3 are needed";
  } else if (!(scan.range_max > 0.0) || !std::isfinite(scan.range_max)) {
    why << "scan range_max must be positive and finite, got " << scan.range_max;
  } else {
    for (std::size_t i = 1; i < scan.angles.size(); ++i) {
      if (!(scan.angles[i] > scan.angles[i - 1])) {
        why << "scan angles must increase strictly; angle " << i << " = " << scan.angles[i]
            << " follows " << scan.angles[i - 1];
        break;
      }
    }
    if (why.str().empty() && scan.angles.back() - scan.angles.front() > kTwoPi + 1e-9) {
      why << "scan angles span " << scan.angles.back() - scan.angles.front() << " rad > 2*pi";
    }
  }
  if (!why.str().empty()) throw std::invalid_argument("LocalFreeSpace: " + why.str());
}

LocalFreeSpace LocalFreeSpace::fromScan(const Pose2& pose, const Scan& scan, double body_radius,
                                        const LocalFreeSpaceOptions& options) {
  validateScan(scan);
  if (!(body_radius >= 0.0) || body_radius >= scan.range_max) {
    std::ostringstream why;
    why << "LocalFreeSpace: body radius " << body_radius << " must be in [0, range_max = "
        << scan.range_max << ")";
    throw std::invalid_argument(why.str());
  }
  const double rmax = scan.range_max;
  const double r = body_radius;

  // Step 1: clip, treat NaN / below-cutoff as free; fill a field of view under 2*pi with
  // rmax at the scan's mean spacing.
  std::vector<double> angles = scan.angles;
  std::vector<double> ranges(scan.ranges.size());
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double v = scan.ranges[i];
    ranges[i] = (std::isnan(v) || v < scan.range_cutoff) ? rmax : std::min(v, rmax);
  }
  const double span = angles.back() - angles.front();
  const double step = span / static_cast<double>(angles.size() - 1);
  const double gap = kTwoPi - span;
  if (gap > 1.5 * step) {
    const int fill = static_cast<int>(std::floor(gap / step + 1e-9)) - 1;
    const double start = angles.back();
    for (int k = 1; k <= fill; ++k) {
      angles.push_back(start + k * gap / (fill + 1));
      ranges.push_back(rmax);
    }
  }
  const std::size_t n = ranges.size();

  LocalFreeSpace lf;
  lf.center_ = pose.position;
  lf.min_range_ = *std::min_element(ranges.begin(), ranges.end());
  if (options.contact_tolerance > 0.0) {
    // Contact within the tolerance reads as touching (range r); deeper is a penetration.
    if (lf.min_range_ < r - options.contact_tolerance) return lf;
    for (double& v : ranges) v = std::max(v, r);
    lf.min_range_ = std::max(lf.min_range_, r);
  } else if (lf.min_range_ <= r + 1e-9) {
    // A body already touching something: no free space to move into (stop).
    return lf;
  }

  // Step 2: strict local minima of the cyclic profile; a plateau lower than both neighbours
  // counts once, at its middle.
  std::vector<std::size_t> minima;
  {
    std::vector<bool> seen(n, false);
    for (std::size_t i = 0; i < n; ++i) {
      if (seen[i] || ranges[i] >= rmax) continue;
      std::size_t lo = i, hi = i;  // extend plateau (cyclic), at most n steps
      std::size_t len = 1;
      while (len < n && ranges[(lo + n - 1) % n] == ranges[i]) { lo = (lo + n - 1) % n; ++len; }
      while (len < n && ranges[(hi + 1) % n] == ranges[i]) { hi = (hi + 1) % n; ++len; }
      for (std::size_t k = 0, j = lo; k < len; ++k, j = (j + 1) % n) seen[j] = true;
      if (len >= n) continue;
      if (ranges[(lo + n - 1) % n] > ranges[i] && ranges[(hi + 1) % n] > ranges[i]) {
        minima.push_back((lo + len / 2) % n);
      }
    }
  }

  // Step 4 (footprint): vertices at (R_j - r)/2 along every ray, robot-centred.
  Polygon footprint;
  footprint.reserve(n);
  for (std::size_t j = 0; j < n; ++j) {
    const double a = angles[j] + pose.psi;
    footprint.emplace_back(0.5 * (ranges[j] - r) * std::cos(a), 0.5 * (ranges[j] - r) * std::sin(a));
  }
  // Step 3: the box of half-width (rmax - r)/2 and the max-margin half-planes
  // {q : (q - m_k)·n_k >= 0}, m_k = (R_k - r)/2 u_k, n_k = -u_k.
  const double hw = 0.5 * (rmax - r);
  Polygon region = footprint;
  const Vec2 box_normals[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  for (const Vec2& nb : box_normals) region = clipHalfPlane(region, -hw * nb, nb);
  for (std::size_t k : minima) {
    double a = angles[k] + pose.psi;
    double rk = ranges[k];
    const std::size_t km = (k + n - 1) % n, kp = (k + 1) % n;
    if (options.refine_minima && ranges[km] < rmax && ranges[kp] < rmax) {
      // Vertex of the parabola through the three rays (uniform spacing assumed locally).
      const double curv = ranges[km] - 2.0 * rk + ranges[kp];
      const double da = 0.5 * (geometry::wrapAngle(angles[kp] - angles[km]));
      // Only where the profile is smooth: a neighbour across a depth discontinuity (another
      // obstacle, a concave corner) says nothing about this surface's curvature.
      const double smooth = std::max(0.02, rk * 2.0 * da);
      if (curv > 0.0 && da > 0.0 && std::abs(ranges[km] - rk) <= smooth && std::abs(ranges[kp] - rk) <= smooth) {
        const double delta = std::clamp(0.5 * (ranges[km] - ranges[kp]) / curv, -0.5, 0.5);
        a += delta * da;
        // The parabola's value at delta (its vertex unless clamped), never below what a flat
        // surface between the two rays could be: R_k cos(da) (the nearest ray is at most da
        // from the closest point). That floor keeps the max-margin line off the robot centre.
        const double at = rk + 0.5 * delta * (ranges[kp] - ranges[km]) + 0.5 * delta * delta * curv;
        rk = std::max(std::min(rk, at), rk * std::cos(da));
      }
    }
    // In contact mode the refined minimum never moves the max-margin line past the centre.
    if (options.contact_tolerance > 0.0) rk = std::max(rk, r);
    const Vec2 u(std::cos(a), std::sin(a));
    region = clipHalfPlane(region, 0.5 * (rk - r) * u, -u);
    lf.minima_points_.push_back(pose.position + rk * u);
  }
  region = dropDuplicates(region, 1e-12);
  if (region.size() < 3) return lf;
  for (Vec2& q : region) q += pose.position;
  lf.polygon_ = std::move(region);
  return lf;
}

Vec2 LocalFreeSpace::project(const Vec2& p) const {
  if (empty()) return center_;
  if (geometry::contains(polygon_, p)) return p;
  Vec2 best = center_;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polygon_.size(); ++i) {
    const Vec2 q =
        geometry::closestPointOnSegment(polygon_[i], polygon_[(i + 1) % polygon_.size()], p);
    const double d = (q - p).squaredNorm();
    if (d < best_d) { best_d = d; best = q; }
  }
  return best;
}

double LocalFreeSpace::reach(const Vec2& unit_direction) const {
  if (empty()) return 0.0;
  // Own ray cast with a tolerance on the edge parameter: a ray through a vertex exactly (the
  // max-margin vertex lies on the heading when the robot drives straight at an obstacle's
  // closest point) must not slip between the two edges that share it and report no exit.
  const Vec2& o = center_;
  const Vec2& d = unit_direction;
  double best = std::numeric_limits<double>::infinity();
  const std::size_t m = polygon_.size();
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2& p = polygon_[i];
    const Vec2 e = polygon_[(i + 1) % m] - p;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-15) continue;
    const Vec2 w = p - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t > 1e-12 && u >= -1e-9 && u <= 1.0 + 1e-9) best = std::min(best, t);
  }
  return std::isfinite(best) ? best : 0.0;
}

Vec2 LocalFreeSpace::projectOnRay(const Vec2& direction, const Vec2& p) const {
  const double len = direction.norm();
  if (empty() || len == 0.0) return center_;
  const Vec2 u = direction / len;
  const double s = std::clamp((p - center_).dot(u), 0.0, reach(u));
  return center_ + s * u;
}

Vec2 LocalFreeSpace::projectOnSegmentTo(const Vec2& goal, const Vec2& p) const {
  const Vec2 d = goal - center_;
  const double len = d.norm();
  if (empty() || len == 0.0) return center_;
  const Vec2 u = d / len;
  const double s = std::clamp((p - center_).dot(u), 0.0, std::min(len, reach(u)));
  return center_ + s * u;
}

Vec2 fullyActuatedLaw(const LocalFreeSpace& lf, const Vec2& target, double k, double v_max) {
  if (lf.empty()) return Vec2::Zero();
  Vec2 u = -k * (lf.center() - lf.project(target));
  const double norm = u.norm();
  if (norm > v_max && norm > 0.0) u *= v_max / norm;
  return u;
}

UnicycleGoals unicycleGoals(const LocalFreeSpace& lf, double psi, const Vec2& target,
                            AngularGoal variant) {
  const Vec2 e(std::cos(psi), std::sin(psi));
  UnicycleGoals g;
  g.linear = lf.projectOnRay(e, target);
  g.angular = lf.project(target);
  if (variant == AngularGoal::kMeanWithGoalSegment) {
    g.angular = 0.5 * (g.angular + lf.projectOnSegmentTo(target, target));
  }
  return g;
}

UnicycleCommand unicycleLaw(const Vec2& x, double psi, const UnicycleGoals& goals, double k_v,
                            double k_omega) {
  const Vec2 e(std::cos(psi), std::sin(psi));
  const Vec2 eperp(-e.y(), e.x());
  const Vec2 dl = goals.linear - x;
  const Vec2 da = goals.angular - x;
  UnicycleCommand c;
  c.v = std::max(0.0, k_v * e.dot(dl));
  c.omega = (da.squaredNorm() > 0.0) ? k_omega * std::atan2(eperp.dot(da), e.dot(da)) : 0.0;
  return c;
}

}  // namespace rimp::reactive
