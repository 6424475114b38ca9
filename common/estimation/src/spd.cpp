#include "rimp/estimation/spd.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rimp::estimation {
namespace {

// Empty string when SPD, otherwise why not.
std::string spdProblem(const Eigen::MatrixXd& m, double symmetry_tolerance) {
  if (m.rows() == 0 || m.rows() != m.cols()) {
    std::ostringstream out;
    out << "is " << m.rows() << "x" << m.cols() << ", not a non-empty square matrix";
    return out.str();
  }
  if (!m.allFinite()) return "has a non-finite entry";
  const double scale = std::max(1e-300, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > symmetry_tolerance * scale) return "is not symmetric";
  Eigen::LLT<Eigen::MatrixXd> llt(m);
  if (llt.info() != Eigen::Success) return "is not positive definite (Cholesky failed)";
  if (llt.matrixLLT().diagonal().minCoeff() <= 0.0) return "is not positive definite (zero pivot)";
  return {};
}

}  // namespace

bool isSymmetricPositiveDefinite(const Eigen::MatrixXd& m, double symmetry_tolerance) {
  return spdProblem(m, symmetry_tolerance).empty();
}

void requireSymmetricPositiveDefinite(const Eigen::MatrixXd& m, const std::string& what) {
  const std::string problem = spdProblem(m, 1e-9);
  if (!problem.empty()) throw std::invalid_argument(what + " " + problem);
}

Eigen::MatrixXd symmetrized(const Eigen::MatrixXd& m) { return 0.5 * (m + m.transpose()); }

bool isLoewnerLessEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tolerance) {
  const Eigen::MatrixXd difference = symmetrized(b - a);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(difference, Eigen::EigenvaluesOnly);
  return solver.eigenvalues().minCoeff() >= -tolerance;
}

bool isLoewnerLessEqual(const Eigen::Matrix2d& a, const Eigen::Matrix2d& b, double tolerance) {
  // A symmetric 2x2 matrix is PSD iff its trace and determinant are non-negative; use the
  // smallest eigenvalue so that the tolerance has the same meaning as in the dense version.
  const double p = b(0, 0) - a(0, 0);
  const double q = b(1, 1) - a(1, 1);
  const double r = 0.5 * ((b(0, 1) - a(0, 1)) + (b(1, 0) - a(1, 0)));
  const double mean = 0.5 * (p + q);
  const double radius = std::sqrt(0.25 * (p - q) * (p - q) + r * r);
  return mean - radius >= -tolerance;
}

}  // namespace rimp::estimation
