// The camera of the paper's observation model (1) and its visibility rule (informative.md §1).
//
// For each visible object i: y_i = Rot(psi)^T (p_i - x) + v_i, v_i ~ N(0, R_i), i.e. linear in
// p_i with M_i = Rot(psi)^T and a known offset -Rot(psi)^T x (which moves only the mean).
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/scenario/scenario.hpp"

#include <Eigen/Core>

#include <vector>

namespace rimp::estimation {

using geometry::Disk;
using geometry::Polygon;
using geometry::Pose2;
using geometry::Vec2;

/// The map a line of sight is checked against: an optional outer boundary (empty = none)
/// and obstacles (polygons and disks). The planner passes the map known so far; the
/// simulator passes the true one.
struct VisibilityMap {
  Polygon boundary;
  std::vector<Polygon> polygons;
  std::vector<Disk> disks;
};

/// True when the closed segment [a, b] touches no obstacle and does not leave the boundary.
bool isSegmentFree(const VisibilityMap& map, const Vec2& a, const Vec2& b);

struct CameraModel {
  double range{3.0};                ///< sensing range [m]
  double fov{2.0 * 3.14159265358979323846};  ///< field of view centred on the heading [rad]
  double noise_fraction{0.05};      ///< sigma = noise_fraction * distance (paper: 5 %)
  double noise_floor{0.01};         ///< sigma_min [m]
  bool per_axis{false};             ///< R = diag((f y_x)^2, (f y_y)^2) in the robot frame

  static CameraModel fromSensorSpec(const scenario::SensorSpec& sensor);

  /// Throws std::invalid_argument when a parameter is out of its domain.
  void validate() const;

  /// Rot(psi)^T, the measurement matrix M_i of every object.
  static Eigen::Matrix2d measurementMatrix(double psi);

  /// Noise-free reading Rot(psi)^T (p - x).
  static Vec2 predictMeasurement(const Pose2& robot, const Vec2& p);

  bool inRange(const Vec2& x, const Vec2& p) const;
  bool inFieldOfView(const Pose2& robot, const Vec2& p) const;

  /// Visible = within range, within the field of view and the segment robot -> p free in map.
  bool isVisible(const Pose2& robot, const Vec2& p, const VisibilityMap& map) const;

  /// R_i, in the robot frame, evaluated at p (the planner and the online filter pass the
  /// current mean). Isotropic: sigma = max(floor, f |p - x|), R = sigma^2 I. Per axis:
  /// sigma_a = max(floor, f |y_a|) with y = Rot(psi)^T (p - x).
  Eigen::Matrix2d noiseCovariance(const Pose2& robot, const Vec2& p) const;
};

}  // namespace rimp::estimation
