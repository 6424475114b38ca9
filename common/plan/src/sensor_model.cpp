#include "rimp/plan/sensor_model.hpp"

#include <cmath>
#include <sstream>

namespace rimp::plan {

estimation::VisibilityMap visibilityMap(const PlanningMap& map) { return {map.boundary, map.polygons, map.disks}; }

Pose2 measurementPose(const Vec2& w, const Vec2& mean) {
  const Vec2 delta = mean - w;
  return {w, delta.squaredNorm() > 0.0 ? std::atan2(delta.y(), delta.x()) : 0.0};
}

std::string Sighting::explain() const {
  std::ostringstream o;
  o.precision(3);
  if (visible()) {
    o << "in view (" << distance << " m <= " << range << " m)";
    return o.str();
  }
  const char* sep = "";
  if (!in_range) {
    o << "out of range (" << distance << " m > " << range << " m)";
    sep = ", ";
  }
  if (!in_field_of_view) {
    o << sep << "outside the field of view (|bearing| " << std::abs(bearing) << " rad > " << 0.5 * fov << " rad)";
    sep = ", ";
  }
  if (!line_of_sight) o << sep << "occluded in the plan's map";
  return o.str();
}

SensorModel::SensorModel(const scenario::SensorSpec& sensor, const PlanningMap& map)
    : camera_(estimation::CameraModel::fromSensorSpec(sensor)), map_(visibilityMap(map)) {}

Sighting SensorModel::sighting(const Pose2& pose, const Vec2& p) const {
  Sighting s;
  s.range = camera_.range;
  s.fov = camera_.fov;
  const Vec2 d = p - pose.position;
  s.distance = d.norm();
  s.bearing = d.squaredNorm() > 0.0 ? geometry::wrapAngle(std::atan2(d.y(), d.x()) - pose.psi) : 0.0;
  s.in_range = camera_.inRange(pose.position, p);
  s.in_field_of_view = camera_.inFieldOfView(pose, p);
  s.line_of_sight = estimation::isSegmentFree(map_, pose.position, p);
  return s;
}

}  // namespace rimp::plan
