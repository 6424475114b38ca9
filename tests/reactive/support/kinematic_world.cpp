#include "kinematic_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rimp::reactive::testing {

Scan KinematicWorld::scan(const Pose2& pose, const std::vector<double>& angles,
                          double range_max) const {
  Scan s;
  s.angles = angles;
  s.range_max = range_max;
  s.ranges.reserve(angles.size());
  for (double a : angles) {
    const Vec2 d(std::cos(pose.psi + a), std::sin(pose.psi + a));
    double best = range_max;
    auto take = [&](const std::optional<double>& t) {
      if (t && *t >= 0.0) best = std::min(best, *t);
    };
    take(geometry::rayPolygonIntersection(pose.position, d, workspace));
    for (const Polygon& p : polygons) take(geometry::rayPolygonIntersection(pose.position, d, p));
    for (const Disk& k : disks) take(geometry::rayDiskIntersection(pose.position, d, k));
    s.ranges.push_back(best);
  }
  return s;
}

double KinematicWorld::clearance(const Vec2& p) const {
  double c = -geometry::signedDistance(workspace, p);
  for (const Polygon& q : polygons) c = std::min(c, geometry::signedDistance(q, p));
  for (const Disk& k : disks) c = std::min(c, (p - k.center).norm() - k.radius);
  return c;
}

std::vector<double> fullTurnAngles(int n, bool include_end) {
  const double pi = 3.14159265358979323846;
  std::vector<double> a(n);
  const double step = include_end ? 2.0 * pi / (n - 1) : 2.0 * pi / n;
  for (int i = 0; i < n; ++i) a[i] = -pi + i * step;
  return a;
}

Pose2 integrateUnicycle(const Pose2& pose, double v, double omega, double dt) {
  Pose2 next = pose;
  if (std::abs(omega) < 1e-9) {
    next.position += v * dt * Vec2(std::cos(pose.psi), std::sin(pose.psi));
  } else {
    const double psi1 = pose.psi + omega * dt;
    next.position += (v / omega) * Vec2(std::sin(psi1) - std::sin(pose.psi),
                                        std::cos(pose.psi) - std::cos(psi1));
    next.psi = geometry::wrapAngle(psi1);
  }
  return next;
}

}  // namespace rimp::reactive::testing
