// The Riccati map xi(w, Sigma) of problem (2f): the covariance after measuring from waypoint w.
// With A = I and Q = 0 it is the Kalman measurement update of the covariance alone; it does not
// depend on the readings (Atanasov et al., ICRA 2014), which is why the plan is computed offline.
#pragma once

#include "rimp/estimation/camera_model.hpp"
#include "rimp/estimation/kalman.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <optional>
#include <vector>

namespace rimp::estimation {

class RiccatiMap {
 public:
  /// `means` are where visibility and R are evaluated (the planner: the prior means).
  RiccatiMap(CameraModel camera, VisibilityMap map, std::vector<Vec2> means);

  const CameraModel& camera() const { return camera_; }
  const VisibilityMap& map() const { return map_; }
  const std::vector<Vec2>& means() const { return means_; }
  int objectCount() const { return static_cast<int>(means_.size()); }

  /// Visible objects from w with their R.
  std::vector<MeasurementNoise> measurementsAt(const Pose2& w) const;
  /// R of object i from w when it is visible.
  std::optional<Eigen::Matrix2d> noiseOf(const Pose2& w, int index) const;

  /// Dense reference: xi over the full joint covariance (2N x 2N).
  Eigen::MatrixXd apply(const Pose2& w, const Eigen::MatrixXd& Sigma) const;
  /// Over the joint covariance of the objects `indices` only (exact when those objects are
  /// uncorrelated with all others).
  Eigen::MatrixXd applySubset(const Pose2& w, const std::vector<int>& indices,
                              const Eigen::MatrixXd& Sigma) const;
  /// Per-object fast path: the 2x2 block of object i (exact for a block-diagonal joint).
  Eigen::Matrix2d applyBlock(const Pose2& w, int index, const Eigen::Matrix2d& Sigma) const;

 private:
  CameraModel camera_;
  VisibilityMap map_;
  std::vector<Vec2> means_;
};

/// The covariance after one measurement of an object at distance d with prior `prior`
/// (std::nullopt: an uninformative prior, i.e. the posterior is R itself).
Eigen::Matrix2d singleShotCovariance(const CameraModel& camera, double distance,
                                     const std::optional<Eigen::Matrix2d>& prior);

/// The largest distance from which one measurement brings det Sigma to eps or below
/// (bisection on the monotone map d -> det); 0 when no distance does.
double singleShotDistance(const CameraModel& camera, double eps,
                          const std::optional<Eigen::Matrix2d>& prior);

}  // namespace rimp::estimation
