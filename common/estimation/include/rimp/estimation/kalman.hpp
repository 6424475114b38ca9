// Kalman filter over the joint object state p = (p_1, ..., p_N) in R^{2N} (informative.md §1).
//
// Objects are static unless grasped: A = I, Q = 0, so the prediction step is the identity and
// the filter is its measurement update. The update is the Joseph form
//   S = M P M^T + R,  K = P M^T S^{-1},  P+ = (I - K M) P (I - K M)^T + K R K^T,
// computed with a Cholesky factorization of S (never an explicit inverse) and symmetrized.
// An object without a measurement contributes no rows, so its block is unchanged.
#pragma once

#include "rimp/estimation/camera_model.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <vector>

namespace rimp::estimation {

/// One camera reading of object `index` (0-based position in the belief), taken from `robot`.
/// y = Rot(psi)^T (p_index - x) + v, v ~ N(0, R).
struct ObjectMeasurement {
  int index{0};
  Vec2 y{0.0, 0.0};
  Eigen::Matrix2d R{Eigen::Matrix2d::Identity()};
};

/// Only the covariance part of a measurement (the planner's Riccati map needs no y).
struct MeasurementNoise {
  int index{0};
  Eigen::Matrix2d R{Eigen::Matrix2d::Identity()};
};

/// Joseph-form update of a dense covariance P (n x n) with the stacked measurement matrix M
/// (m x n) and noise R (m x m, SPD). When mean and innovation are given, mean += K innovation.
/// Throws std::invalid_argument on mismatched sizes or a non-SPD innovation covariance.
void josephUpdate(Eigen::MatrixXd& P, const Eigen::MatrixXd& M, const Eigen::MatrixXd& R,
                  Eigen::VectorXd* mean = nullptr, const Eigen::VectorXd* innovation = nullptr);

/// The same for one 2x2 block (the per-object fast path); no allocation.
void josephUpdate(Eigen::Matrix2d& P, const Eigen::Matrix2d& M, const Eigen::Matrix2d& R,
                  Vec2* mean = nullptr, const Vec2* innovation = nullptr);

/// The simple form P+ = (I - K M) P, for cross-checks in tests only (it loses symmetry and
/// positive definiteness under round-off; the filter never uses it).
Eigen::MatrixXd simpleFormUpdate(const Eigen::MatrixXd& P, const Eigen::MatrixXd& M,
                                 const Eigen::MatrixXd& R);

/// Information form P+ = (P^{-1} + M^T R^{-1} M)^{-1} via factorizations, for cross-checks.
Eigen::MatrixXd informationFormUpdate(const Eigen::MatrixXd& P, const Eigen::MatrixXd& M,
                                      const Eigen::MatrixXd& R);

/// Dense joint Gaussian N(mean, covariance) over 2N coordinates: the reference implementation.
class JointGaussian {
 public:
  JointGaussian() = default;
  /// Throws std::invalid_argument unless mean has 2N entries, covariance is 2N x 2N and SPD.
  JointGaussian(Eigen::VectorXd mean, Eigen::MatrixXd covariance);
  /// Block-diagonal joint from per-object means and 2x2 covariances.
  static JointGaussian fromBlocks(const std::vector<Vec2>& means,
                                  const std::vector<Eigen::Matrix2d>& covariances);

  int objectCount() const { return static_cast<int>(mean_.size() / 2); }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }
  Vec2 meanOf(int index) const;
  /// The marginal of object i: its 2x2 diagonal block.
  Eigen::Matrix2d marginal(int index) const;

  /// Measurement update with actual readings (the online filter).
  void update(const Pose2& robot, const std::vector<ObjectMeasurement>& measurements);
  /// Covariance-only update (the Riccati map).
  void updateCovariance(const Pose2& robot, const std::vector<MeasurementNoise>& noises);

 private:
  void checkIndex(int index) const;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd covariance_;
};

/// Per-object belief: exact when the joint covariance is block-diagonal, which a block-diagonal
/// prior stays under this sensor model (M and R are block-diagonal by object).
class BlockGaussian {
 public:
  BlockGaussian() = default;
  /// Throws std::invalid_argument on size mismatch or a non-SPD block.
  BlockGaussian(std::vector<Vec2> means, std::vector<Eigen::Matrix2d> covariances);

  int objectCount() const { return static_cast<int>(means_.size()); }
  const Vec2& meanOf(int index) const;
  const Eigen::Matrix2d& marginal(int index) const;
  const std::vector<Vec2>& means() const { return means_; }
  const std::vector<Eigen::Matrix2d>& covariances() const { return covariances_; }
  JointGaussian toJoint() const;

  void update(const Pose2& robot, const std::vector<ObjectMeasurement>& measurements);
  void updateCovariance(const Pose2& robot, const std::vector<MeasurementNoise>& noises);

 private:
  void checkIndex(int index) const;
  std::vector<Vec2> means_;
  std::vector<Eigen::Matrix2d> covariances_;
};

/// Readings the camera would give of the objects at `positions` (noise-free), with their R
/// evaluated there: the visible set and R the planner and the online filter agree on.
std::vector<MeasurementNoise> expectedNoise(const CameraModel& camera, const Pose2& robot,
                                            const std::vector<Vec2>& positions,
                                            const VisibilityMap& map);

}  // namespace rimp::estimation
