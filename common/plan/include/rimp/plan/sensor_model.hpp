// The informative planner's sensor model, one implementation for both services: what a
// measurement from a pose is predicted to see (range, field of view and occlusion in the plan's
// map: estimation::CameraModel::isVisible) and the pose the planner takes it from (facing the
// target's mean). rimp-informative evaluates it for its Riccati map and sensing region; the
// executor evaluates the same to decide whether the measurement a waypoint was planned for was
// taken, and what a viewpoint that saw nothing rules out (negative information).
#pragma once

#include "rimp/estimation/camera_model.hpp"
#include "rimp/plan/plan_request.hpp"

#include <string>

namespace rimp::plan {

/// The map a line of sight is checked against: the plan's boundary, polygons and disks.
estimation::VisibilityMap visibilityMap(const PlanningMap& map);

/// The pose of a measurement at w: facing `mean` (heading 0 when w is the mean).
Pose2 measurementPose(const Vec2& w, const Vec2& mean);

/// Why a point is or is not seen from a pose, with the values compared.
struct Sighting {
  bool in_range{false};
  bool in_field_of_view{false};
  bool line_of_sight{false};
  double distance{0.0};  ///< |p - x| [m]
  double range{0.0};     ///< the camera's [m]
  double bearing{0.0};   ///< of p from the heading [rad]
  double fov{0.0};       ///< the camera's [rad]
  bool visible() const { return in_range && in_field_of_view && line_of_sight; }
  /// "out of range (3.02 m > 3 m)", "outside the field of view (|bearing| 1.9 > 1.57 rad)", ...
  std::string explain() const;
};

class SensorModel {
 public:
  SensorModel(const scenario::SensorSpec& sensor, const PlanningMap& map);
  const estimation::CameraModel& camera() const { return camera_; }
  const estimation::VisibilityMap& map() const { return map_; }
  /// The planner's test: p within range, in the field of view and in line of sight from pose.
  bool sees(const Pose2& pose, const Vec2& p) const { return camera_.isVisible(pose, p, map_); }
  Sighting sighting(const Pose2& pose, const Vec2& p) const;

 private:
  estimation::CameraModel camera_;
  estimation::VisibilityMap map_;
};

}  // namespace rimp::plan
