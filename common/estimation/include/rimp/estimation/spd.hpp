// Positive-definiteness checks shared by the filter and the planner.
#pragma once

#include <Eigen/Core>

#include <string>

namespace rimp::estimation {

/// True when m is square, finite, symmetric within a relative tolerance and its Cholesky
/// factorization succeeds with a strictly positive pivot.
bool isSymmetricPositiveDefinite(const Eigen::MatrixXd& m, double symmetry_tolerance = 1e-9);

/// Throws std::invalid_argument naming `what` and the reason when m is not SPD.
void requireSymmetricPositiveDefinite(const Eigen::MatrixXd& m, const std::string& what);

/// (m + m^T) / 2: removes the round-off asymmetry after a covariance update.
Eigen::MatrixXd symmetrized(const Eigen::MatrixXd& m);

/// Loewner order a ⪯ b (b - a positive semidefinite) within tolerance `tolerance` on the smallest
/// eigenvalue of b - a. The planner's dominance pruning rests on this order.
bool isLoewnerLessEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tolerance = 1e-12);

/// The same for 2x2 blocks without allocation.
bool isLoewnerLessEqual(const Eigen::Matrix2d& a, const Eigen::Matrix2d& b, double tolerance = 1e-12);

}  // namespace rimp::estimation
