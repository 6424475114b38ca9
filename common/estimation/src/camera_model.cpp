#include "rimp/estimation/camera_model.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rimp::estimation {

bool isSegmentFree(const VisibilityMap& map, const Vec2& a, const Vec2& b) {
  for (const Polygon& polygon : map.polygons)
    if (geometry::segmentPolygonDistance(a, b, polygon) <= 0.0) return false;
  for (const Disk& disk : map.disks)
    if (geometry::distanceToSegment(a, b, disk.center) <= disk.radius) return false;
  if (map.boundary.size() >= 3) {
    if (!geometry::contains(map.boundary, a) || !geometry::contains(map.boundary, b)) return false;
    // Both ends inside: a segment leaves a (possibly non-convex) boundary by crossing an edge
    // properly, or by passing through a vertex; touching it from inside is allowed.
    const auto cross = [](const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); };
    const std::size_t n = map.boundary.size();
    bool touches = false;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2& c = map.boundary[k];
      const Vec2& d = map.boundary[(k + 1) % n];
      if (!geometry::segmentsIntersect(a, b, c, d)) continue;
      const double o1 = cross(b - a, c - a), o2 = cross(b - a, d - a);
      const double o3 = cross(d - c, a - c), o4 = cross(d - c, b - c);
      if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
        return false;
      touches = true;
    }
    if (touches)
      for (double t : {0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875})
        if (!geometry::contains(map.boundary, a + t * (b - a))) return false;
  }
  return true;
}

CameraModel CameraModel::fromSensorSpec(const scenario::SensorSpec& sensor) {
  CameraModel camera;
  camera.range = sensor.range;
  camera.fov = sensor.fov;
  camera.noise_fraction = sensor.noise_fraction;
  camera.noise_floor = sensor.noise_floor;
  camera.per_axis = sensor.per_axis_noise;
  return camera;
}

void CameraModel::validate() const {
  std::ostringstream problems;
  if (!(std::isfinite(range) && range > 0.0)) problems << " range must be > 0 (got " << range << ");";
  if (!(std::isfinite(fov) && fov > 0.0)) problems << " fov must be > 0 (got " << fov << ");";
  if (!(std::isfinite(noise_fraction) && noise_fraction > 0.0))
    problems << " noise_fraction must be > 0 (got " << noise_fraction << ");";
  if (!(std::isfinite(noise_floor) && noise_floor > 0.0))
    problems << " noise_floor must be > 0 (got " << noise_floor << ");";
  const std::string text = problems.str();
  if (!text.empty()) throw std::invalid_argument("camera model:" + text);
}

Eigen::Matrix2d CameraModel::measurementMatrix(double psi) {
  const double c = std::cos(psi);
  const double s = std::sin(psi);
  Eigen::Matrix2d rotation_transpose;
  rotation_transpose << c, s, -s, c;
  return rotation_transpose;
}

Vec2 CameraModel::predictMeasurement(const Pose2& robot, const Vec2& p) {
  return measurementMatrix(robot.psi) * (p - robot.position);
}

bool CameraModel::inRange(const Vec2& x, const Vec2& p) const { return (p - x).norm() <= range; }

bool CameraModel::inFieldOfView(const Pose2& robot, const Vec2& p) const {
  if (fov >= 2.0 * M_PI) return true;
  const Vec2 delta = p - robot.position;
  if (delta.squaredNorm() == 0.0) return true;
  const double bearing = geometry::wrapAngle(std::atan2(delta.y(), delta.x()) - robot.psi);
  return std::abs(bearing) <= 0.5 * fov;
}

bool CameraModel::isVisible(const Pose2& robot, const Vec2& p, const VisibilityMap& map) const {
  return inRange(robot.position, p) && inFieldOfView(robot, p) && isSegmentFree(map, robot.position, p);
}

Eigen::Matrix2d CameraModel::noiseCovariance(const Pose2& robot, const Vec2& p) const {
  if (!per_axis) {
    const double sigma = std::max(noise_floor, noise_fraction * (p - robot.position).norm());
    return sigma * sigma * Eigen::Matrix2d::Identity();
  }
  const Vec2 y = predictMeasurement(robot, p);
  const double sx = std::max(noise_floor, noise_fraction * std::abs(y.x()));
  const double sy = std::max(noise_floor, noise_fraction * std::abs(y.y()));
  return Eigen::Vector2d(sx * sx, sy * sy).asDiagonal();
}

}  // namespace rimp::estimation
