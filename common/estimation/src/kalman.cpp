#include "rimp/estimation/kalman.hpp"

#include "rimp/estimation/spd.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <sstream>
#include <stdexcept>
#include <string>

namespace rimp::estimation {
namespace {

std::string sizeText(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

void checkUpdateSizes(const Eigen::MatrixXd& P, const Eigen::MatrixXd& M, const Eigen::MatrixXd& R) {
  if (P.rows() != P.cols() || M.cols() != P.rows() || R.rows() != M.rows() || R.cols() != M.rows())
    throw std::invalid_argument("Kalman update: sizes do not match (P " + sizeText(P) + ", M " +
                                sizeText(M) + ", R " + sizeText(R) + ")");
}

}  // namespace

void josephUpdate(Eigen::MatrixXd& P, const Eigen::MatrixXd& M, const Eigen::MatrixXd& R,
                  Eigen::VectorXd* mean, const Eigen::VectorXd* innovation) {
  checkUpdateSizes(P, M, R);
  if (M.rows() == 0) return;  // nothing visible: no rows, no change
  const Eigen::MatrixXd PMt = P * M.transpose();
  const Eigen::MatrixXd S = symmetrized(M * PMt + R);
  Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("Kalman update: innovation covariance S is not positive definite");
  // K = P M^T S^{-1}  <=>  K^T = S^{-1} (M P), S symmetric.
  const Eigen::MatrixXd K = llt.solve(PMt.transpose()).transpose();
  const Eigen::MatrixXd I_KM = Eigen::MatrixXd::Identity(P.rows(), P.cols()) - K * M;
  P = symmetrized(I_KM * P * I_KM.transpose() + K * R * K.transpose());
  if (mean && innovation) {
    if (innovation->size() != M.rows() || mean->size() != P.rows())
      throw std::invalid_argument("Kalman update: mean or innovation has the wrong size");
    *mean += K * (*innovation);
  }
}

void josephUpdate(Eigen::Matrix2d& P, const Eigen::Matrix2d& M, const Eigen::Matrix2d& R,
                  Vec2* mean, const Vec2* innovation) {
  const Eigen::Matrix2d PMt = P * M.transpose();
  Eigen::Matrix2d S = M * PMt + R;
  S = 0.5 * (S + S.transpose()).eval();
  Eigen::LLT<Eigen::Matrix2d> llt(S);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("Kalman update: innovation covariance S is not positive definite");
  const Eigen::Matrix2d K = llt.solve(PMt.transpose()).transpose();
  const Eigen::Matrix2d I_KM = Eigen::Matrix2d::Identity() - K * M;
  Eigen::Matrix2d updated = I_KM * P * I_KM.transpose() + K * R * K.transpose();
  P = 0.5 * (updated + updated.transpose());
  if (mean && innovation) *mean += K * (*innovation);
}

Eigen::MatrixXd simpleFormUpdate(const Eigen::MatrixXd& P, const Eigen::MatrixXd& M,
                                 const Eigen::MatrixXd& R) {
  checkUpdateSizes(P, M, R);
  if (M.rows() == 0) return P;
  const Eigen::MatrixXd PMt = P * M.transpose();
  Eigen::LLT<Eigen::MatrixXd> llt(symmetrized(M * PMt + R));
  const Eigen::MatrixXd K = llt.solve(PMt.transpose()).transpose();
  return (Eigen::MatrixXd::Identity(P.rows(), P.cols()) - K * M) * P;
}

Eigen::MatrixXd informationFormUpdate(const Eigen::MatrixXd& P, const Eigen::MatrixXd& M,
                                      const Eigen::MatrixXd& R) {
  checkUpdateSizes(P, M, R);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(P.rows(), P.cols());
  const Eigen::MatrixXd information =
      Eigen::LLT<Eigen::MatrixXd>(P).solve(I) + M.transpose() * Eigen::LLT<Eigen::MatrixXd>(R).solve(M);
  return symmetrized(Eigen::LLT<Eigen::MatrixXd>(symmetrized(information)).solve(I));
}

// ---- JointGaussian ---------------------------------------------------------------------

JointGaussian::JointGaussian(Eigen::VectorXd mean, Eigen::MatrixXd covariance)
    : mean_(std::move(mean)), covariance_(std::move(covariance)) {
  if (mean_.size() % 2 != 0)
    throw std::invalid_argument("joint Gaussian: mean has " + std::to_string(mean_.size()) +
                                " entries, expected 2 per object");
  if (!mean_.allFinite()) throw std::invalid_argument("joint Gaussian: mean has a non-finite entry");
  if (covariance_.rows() != mean_.size() || covariance_.cols() != mean_.size())
    throw std::invalid_argument("joint Gaussian: covariance is " + sizeText(covariance_) +
                                ", expected " + std::to_string(mean_.size()) + " square");
  requireSymmetricPositiveDefinite(covariance_, "joint Gaussian: covariance");
}

JointGaussian JointGaussian::fromBlocks(const std::vector<Vec2>& means,
                                        const std::vector<Eigen::Matrix2d>& covariances) {
  if (means.size() != covariances.size())
    throw std::invalid_argument("joint Gaussian: " + std::to_string(means.size()) + " means but " +
                                std::to_string(covariances.size()) + " covariances");
  const Eigen::Index n = static_cast<Eigen::Index>(means.size());
  Eigen::VectorXd mean(2 * n);
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    mean.segment<2>(2 * i) = means[i];
    covariance.block<2, 2>(2 * i, 2 * i) = covariances[i];
  }
  return JointGaussian(mean, covariance);
}

void JointGaussian::checkIndex(int index) const {
  if (index < 0 || index >= objectCount())
    throw std::out_of_range("joint Gaussian: object index " + std::to_string(index) +
                            " outside 0.." + std::to_string(objectCount() - 1));
}

Vec2 JointGaussian::meanOf(int index) const {
  checkIndex(index);
  return mean_.segment<2>(2 * index);
}

Eigen::Matrix2d JointGaussian::marginal(int index) const {
  checkIndex(index);
  return covariance_.block<2, 2>(2 * index, 2 * index);
}

void JointGaussian::update(const Pose2& robot, const std::vector<ObjectMeasurement>& measurements) {
  const Eigen::Index m = static_cast<Eigen::Index>(measurements.size());
  const Eigen::Index n = mean_.size();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * m, n);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  Eigen::VectorXd innovation(2 * m);
  const Eigen::Matrix2d Mi = CameraModel::measurementMatrix(robot.psi);
  for (Eigen::Index k = 0; k < m; ++k) {
    const ObjectMeasurement& z = measurements[k];
    checkIndex(z.index);
    requireSymmetricPositiveDefinite(z.R, "measurement of object index " + std::to_string(z.index) + ": R");
    M.block<2, 2>(2 * k, 2 * z.index) = Mi;
    R.block<2, 2>(2 * k, 2 * k) = z.R;
    // y - (M mu + offset), offset = -Rot^T x.
    innovation.segment<2>(2 * k) = z.y - CameraModel::predictMeasurement(robot, meanOf(z.index));
  }
  josephUpdate(covariance_, M, R, &mean_, &innovation);
}

void JointGaussian::updateCovariance(const Pose2& robot, const std::vector<MeasurementNoise>& noises) {
  const Eigen::Index m = static_cast<Eigen::Index>(noises.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * m, mean_.size());
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  const Eigen::Matrix2d Mi = CameraModel::measurementMatrix(robot.psi);
  for (Eigen::Index k = 0; k < m; ++k) {
    checkIndex(noises[k].index);
    M.block<2, 2>(2 * k, 2 * noises[k].index) = Mi;
    R.block<2, 2>(2 * k, 2 * k) = noises[k].R;
  }
  josephUpdate(covariance_, M, R);
}

// ---- BlockGaussian ---------------------------------------------------------------------

BlockGaussian::BlockGaussian(std::vector<Vec2> means, std::vector<Eigen::Matrix2d> covariances)
    : means_(std::move(means)), covariances_(std::move(covariances)) {
  if (means_.size() != covariances_.size())
    throw std::invalid_argument("block Gaussian: " + std::to_string(means_.size()) + " means but " +
                                std::to_string(covariances_.size()) + " covariances");
  for (std::size_t i = 0; i < means_.size(); ++i) {
    if (!means_[i].allFinite())
      throw std::invalid_argument("block Gaussian: mean of object index " + std::to_string(i) +
                                  " is not finite");
    requireSymmetricPositiveDefinite(covariances_[i],
                                     "block Gaussian: covariance of object index " + std::to_string(i));
  }
}

void BlockGaussian::checkIndex(int index) const {
  if (index < 0 || index >= objectCount())
    throw std::out_of_range("block Gaussian: object index " + std::to_string(index) +
                            " outside 0.." + std::to_string(objectCount() - 1));
}

const Vec2& BlockGaussian::meanOf(int index) const {
  checkIndex(index);
  return means_[index];
}

const Eigen::Matrix2d& BlockGaussian::marginal(int index) const {
  checkIndex(index);
  return covariances_[index];
}

JointGaussian BlockGaussian::toJoint() const { return JointGaussian::fromBlocks(means_, covariances_); }

void BlockGaussian::update(const Pose2& robot, const std::vector<ObjectMeasurement>& measurements) {
  const Eigen::Matrix2d M = CameraModel::measurementMatrix(robot.psi);
  for (const ObjectMeasurement& z : measurements) {
    checkIndex(z.index);
    requireSymmetricPositiveDefinite(z.R, "measurement of object index " + std::to_string(z.index) + ": R");
    const Vec2 innovation = z.y - CameraModel::predictMeasurement(robot, means_[z.index]);
    josephUpdate(covariances_[z.index], M, z.R, &means_[z.index], &innovation);
  }
}

void BlockGaussian::updateCovariance(const Pose2& robot, const std::vector<MeasurementNoise>& noises) {
  const Eigen::Matrix2d M = CameraModel::measurementMatrix(robot.psi);
  for (const MeasurementNoise& noise : noises) {
    checkIndex(noise.index);
    josephUpdate(covariances_[noise.index], M, noise.R);
  }
}

std::vector<MeasurementNoise> expectedNoise(const CameraModel& camera, const Pose2& robot,
                                            const std::vector<Vec2>& positions,
                                            const VisibilityMap& map) {
  std::vector<MeasurementNoise> noises;
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (camera.isVisible(robot, positions[i], map))
      noises.push_back({static_cast<int>(i), camera.noiseCovariance(robot, positions[i])});
  return noises;
}

}  // namespace rimp::estimation
