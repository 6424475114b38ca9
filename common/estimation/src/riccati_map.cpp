#include "rimp/estimation/riccati_map.hpp"

#include <stdexcept>
#include <string>

namespace rimp::estimation {

RiccatiMap::RiccatiMap(CameraModel camera, VisibilityMap map, std::vector<Vec2> means)
    : camera_(std::move(camera)), map_(std::move(map)), means_(std::move(means)) {
  camera_.validate();
}

std::vector<MeasurementNoise> RiccatiMap::measurementsAt(const Pose2& w) const {
  return expectedNoise(camera_, w, means_, map_);
}

std::optional<Eigen::Matrix2d> RiccatiMap::noiseOf(const Pose2& w, int index) const {
  if (index < 0 || index >= objectCount())
    throw std::out_of_range("Riccati map: object index " + std::to_string(index) + " out of range");
  if (!camera_.isVisible(w, means_[index], map_)) return std::nullopt;
  return camera_.noiseCovariance(w, means_[index]);
}

Eigen::MatrixXd RiccatiMap::apply(const Pose2& w, const Eigen::MatrixXd& Sigma) const {
  if (Sigma.rows() != 2 * objectCount() || Sigma.cols() != 2 * objectCount())
    throw std::invalid_argument("Riccati map: covariance must be " + std::to_string(2 * objectCount()) +
                                " square");
  const std::vector<MeasurementNoise> noises = measurementsAt(w);
  const Eigen::Index m = static_cast<Eigen::Index>(noises.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * m, Sigma.rows());
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  const Eigen::Matrix2d Mi = CameraModel::measurementMatrix(w.psi);
  for (Eigen::Index k = 0; k < m; ++k) {
    M.block<2, 2>(2 * k, 2 * noises[k].index) = Mi;
    R.block<2, 2>(2 * k, 2 * k) = noises[k].R;
  }
  Eigen::MatrixXd updated = Sigma;
  josephUpdate(updated, M, R);
  return updated;
}

Eigen::MatrixXd RiccatiMap::applySubset(const Pose2& w, const std::vector<int>& indices,
                                        const Eigen::MatrixXd& Sigma) const {
  const Eigen::Index n = static_cast<Eigen::Index>(indices.size());
  if (Sigma.rows() != 2 * n || Sigma.cols() != 2 * n)
    throw std::invalid_argument("Riccati map: subset covariance must be " + std::to_string(2 * n) + " square");
  std::vector<std::pair<Eigen::Index, Eigen::Matrix2d>> visible;
  for (Eigen::Index k = 0; k < n; ++k)
    if (auto R = noiseOf(w, indices[k])) visible.emplace_back(k, *R);
  const Eigen::Index m = static_cast<Eigen::Index>(visible.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * m, 2 * n);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  const Eigen::Matrix2d Mi = CameraModel::measurementMatrix(w.psi);
  for (Eigen::Index k = 0; k < m; ++k) {
    M.block<2, 2>(2 * k, 2 * visible[k].first) = Mi;
    R.block<2, 2>(2 * k, 2 * k) = visible[k].second;
  }
  Eigen::MatrixXd updated = Sigma;
  josephUpdate(updated, M, R);
  return updated;
}

Eigen::Matrix2d RiccatiMap::applyBlock(const Pose2& w, int index, const Eigen::Matrix2d& Sigma) const {
  Eigen::Matrix2d updated = Sigma;
  if (auto R = noiseOf(w, index)) josephUpdate(updated, CameraModel::measurementMatrix(w.psi), *R);
  return updated;
}

Eigen::Matrix2d singleShotCovariance(const CameraModel& camera, double distance,
                                     const std::optional<Eigen::Matrix2d>& prior) {
  const Pose2 robot{Vec2(0.0, 0.0), 0.0};
  const Vec2 object(distance, 0.0);
  const Eigen::Matrix2d R = camera.noiseCovariance(robot, object);
  if (!prior) return R;  // M = Rot^T is orthogonal and psi = 0: Sigma+ = M^{-1} R M^{-T} = R
  Eigen::Matrix2d Sigma = *prior;
  josephUpdate(Sigma, CameraModel::measurementMatrix(robot.psi), R);
  return Sigma;
}

double singleShotDistance(const CameraModel& camera, double eps,
                          const std::optional<Eigen::Matrix2d>& prior) {
  const auto det_at = [&](double d) { return singleShotCovariance(camera, d, prior).determinant(); };
  if (det_at(0.0) > eps) return 0.0;
  double lo = 0.0;
  double hi = 1.0;
  while (det_at(hi) <= eps && hi < 1e6) hi *= 2.0;
  for (int k = 0; k < 200 && hi - lo > 1e-12; ++k) {
    const double mid = 0.5 * (lo + hi);
    (det_at(mid) <= eps ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace rimp::estimation
