#include "rimp/estimation/negative_information.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <stdexcept>

namespace rimp::estimation {

MissUpdate missedDetectionUpdate(const Eigen::Vector2d& mean, const Eigen::Matrix2d& covariance,
                                 const std::function<bool(const Eigen::Vector2d&)>& visible, double p_detect,
                                 int grid, double max_mass) {
  if (!(p_detect > 0.0 && p_detect <= 1.0)) throw std::invalid_argument("missedDetectionUpdate: p_detect not in (0, 1]");
  return weightedMissUpdate(
      mean, covariance, [&](const Eigen::Vector2d& p) { return visible(p) ? 1.0 - p_detect : 1.0; }, grid, max_mass);
}

MissUpdate weightedMissUpdate(const Eigen::Vector2d& mean, const Eigen::Matrix2d& covariance,
                              const std::function<double(const Eigen::Vector2d&)>& kept_at, int grid,
                                 double max_mass) {
  if (grid < 11) throw std::invalid_argument("missedDetectionUpdate: grid needs at least 11 points per axis");
  const Eigen::LLT<Eigen::Matrix2d> llt(covariance);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("missedDetectionUpdate: covariance not positive definite");
  const Eigen::Matrix2d L = llt.matrixL();
  MissUpdate out;
  out.mean = mean;
  out.covariance = covariance;
  out.mode = mean;
  double mode_weight = -1.0;
  // p = mean + L z, z at the centres of an even square grid of cells over [-4.5, 4.5]^2 (the
  // midpoint rule; no centre lies on the axes through the mean), weighted by the standard normal.
  const double extent = 4.5;
  if (grid % 2 == 1) ++grid;
  const double h = 2.0 * extent / grid;
  double total = 0.0, kept = 0.0;
  Eigen::Vector2d m1 = Eigen::Vector2d::Zero();
  Eigen::Matrix2d m2 = Eigen::Matrix2d::Zero();
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j) {
      const Eigen::Vector2d z(-extent + (i + 0.5) * h, -extent + (j + 0.5) * h);
      const double w = std::exp(-0.5 * z.squaredNorm());
      const Eigen::Vector2d p = mean + L * z;
      const double miss = kept_at(p);
      total += w;
      kept += w * miss;
      if (w * miss > mode_weight) {
        mode_weight = w * miss;
        out.mode = p;
      }
      m1 += w * miss * p;
      m2 += w * miss * p * p.transpose();
    }
  out.seen_mass = 1.0 - kept / total;
  if (out.seen_mass < 1e-6 || out.seen_mass > max_mass) {
    out.mode = mean;
    return out;
  }
  const Eigen::Vector2d mu = m1 / kept;
  Eigen::Matrix2d cov = m2 / kept - mu * mu.transpose();
  cov = 0.5 * (cov + cov.transpose());
  // The grid resolves the truncated density down to about (h sigma)^2 / 12 per axis; keep the
  // result positive definite at that floor.
  const Eigen::Matrix2d floor = (h * h / 12.0) * (L * L.transpose());
  if (Eigen::LLT<Eigen::Matrix2d>(cov).info() != Eigen::Success) cov += floor;
  out.mean = mu;
  out.covariance = cov;
  out.changed = true;
  return out;
}

}  // namespace rimp::estimation
