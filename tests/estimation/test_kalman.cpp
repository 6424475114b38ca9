#include "rimp/estimation/kalman.hpp"
#include "rimp/estimation/riccati_map.hpp"
#include "rimp/estimation/spd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace rimp::estimation {
namespace {

Eigen::MatrixXd randomSpd(std::mt19937_64& rng, int n, double scale = 1.0) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) A(r, c) = normal(rng);
  return scale * (A * A.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n));
}

// A stacked measurement of a random subset of objects, M rows = Rot(psi)^T per visible object.
struct StackedMeasurement {
  Eigen::MatrixXd M;
  Eigen::MatrixXd R;
};

StackedMeasurement randomMeasurement(std::mt19937_64& rng, int objects, double psi) {
  std::vector<int> visible;
  std::bernoulli_distribution coin(0.6);
  for (int i = 0; i < objects; ++i)
    if (coin(rng)) visible.push_back(i);
  if (visible.empty()) visible.push_back(0);
  const int m = static_cast<int>(visible.size());
  StackedMeasurement z{Eigen::MatrixXd::Zero(2 * m, 2 * objects), Eigen::MatrixXd::Zero(2 * m, 2 * m)};
  for (int k = 0; k < m; ++k) {
    z.M.block<2, 2>(2 * k, 2 * visible[k]) = CameraModel::measurementMatrix(psi);
    z.R.block<2, 2>(2 * k, 2 * k) = randomSpd(rng, 2, 0.01);
  }
  return z;
}

TEST(Kalman, CovarianceAndInformationFormsAgree) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial % 5;
    const Eigen::MatrixXd P = randomSpd(rng, 2 * n);
    const StackedMeasurement z = randomMeasurement(rng, n, 0.3 * trial);
    Eigen::MatrixXd joseph = P;
    josephUpdate(joseph, z.M, z.R);
    const Eigen::MatrixXd information = informationFormUpdate(P, z.M, z.R);
    EXPECT_LT((joseph - information).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
  }
}

TEST(Kalman, JosephAndSimpleFormsAgree) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial % 4;
    const Eigen::MatrixXd P = randomSpd(rng, 2 * n);
    const StackedMeasurement z = randomMeasurement(rng, n, -0.7 * trial);
    Eigen::MatrixXd joseph = P;
    josephUpdate(joseph, z.M, z.R);
    EXPECT_LT((joseph - simpleFormUpdate(P, z.M, z.R)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_TRUE(isSymmetricPositiveDefinite(joseph));
    EXPECT_EQ(joseph, joseph.transpose());
  }
}

TEST(Kalman, UnseenObjectKeepsItsBlockExactly) {
  const std::vector<Vec2> means{{1.0, 0.0}, {9.0, 0.0}};
  const std::vector<Eigen::Matrix2d> covariances{Eigen::Matrix2d::Identity(),
                                                 (Eigen::Matrix2d() << 2.0, 0.3, 0.3, 1.0).finished()};
  CameraModel camera;  // range 3: object 1 (index 1) is 9 m away
  const RiccatiMap xi(camera, {}, means);
  const Pose2 w{Vec2(0.0, 0.0), 0.4};
  ASSERT_EQ(xi.measurementsAt(w).size(), 1u);
  const Eigen::MatrixXd joint = JointGaussian::fromBlocks(means, covariances).covariance();
  const Eigen::MatrixXd after = xi.apply(w, joint);
  const Eigen::Matrix2d unseen = after.block(2, 2, 2, 2);
  const Eigen::Matrix2d seen = after.block(0, 0, 2, 2);
  EXPECT_EQ(unseen, covariances[1]);
  EXPECT_LT(seen.determinant(), 1e-3);
  const Eigen::Matrix2d block_after = xi.applyBlock(w, 1, covariances[1]);
  EXPECT_EQ(block_after, covariances[1]);
}

TEST(Kalman, IsotropicNoiseMakesCovarianceIndependentOfHeading) {
  const Vec2 mean(2.0, 1.0);
  const Eigen::Matrix2d prior = (Eigen::Matrix2d() << 1.5, -0.4, -0.4, 0.7).finished();
  CameraModel camera;
  const RiccatiMap xi(camera, {}, {mean});
  const Eigen::Matrix2d reference = xi.applyBlock({Vec2(0.0, 0.0), 0.0}, 0, prior);
  for (double psi : {0.5, 1.3, -2.0, 3.1})
    EXPECT_LT((xi.applyBlock({Vec2(0.0, 0.0), psi}, 0, prior) - reference).cwiseAbs().maxCoeff(), 1e-12);

  // The per-axis reading depends on the heading: the switch really changes the model.
  CameraModel per_axis = camera;
  per_axis.per_axis = true;
  const RiccatiMap xi_axis(per_axis, {}, {mean});
  const Eigen::Matrix2d a = xi_axis.applyBlock({Vec2(0.0, 0.0), 0.0}, 0, prior);
  const Eigen::Matrix2d b = xi_axis.applyBlock({Vec2(0.0, 0.0), 0.9}, 0, prior);
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Kalman, MeasurementNeverIncreasesUncertaintyAndTheMapIsMonotone) {
  std::mt19937_64 rng(3);
  CameraModel camera;
  const Vec2 mean(1.0, 1.0);
  const RiccatiMap xi(camera, {}, {mean});
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Matrix2d small = randomSpd(rng, 2, 0.5);
    const Eigen::Matrix2d large = small + Eigen::Matrix2d(randomSpd(rng, 2, 0.2));
    const Pose2 w{Vec2(0.1 * trial - 1.0, -0.5), 0.2 * trial};
    const Eigen::Matrix2d after_small = xi.applyBlock(w, 0, small);
    const Eigen::Matrix2d after_large = xi.applyBlock(w, 0, large);
    EXPECT_TRUE(isLoewnerLessEqual(after_small, small, 1e-12));
    EXPECT_TRUE(isLoewnerLessEqual(after_small, after_large, 1e-12));  // Sigma_a <= Sigma_b => xi(a) <= xi(b)
  }
  // Closer measurements are better (noise grows with distance).
  double previous = 0.0;
  for (double d = 0.1; d <= 3.0; d += 0.1) {
    const double det = xi.applyBlock({mean - Vec2(d, 0.0), 0.0}, 0, Eigen::Matrix2d::Identity()).determinant();
    EXPECT_GE(det, previous);
    previous = det;
  }
}

TEST(Kalman, BlockDiagonalPriorStaysBlockDiagonal) {
  std::mt19937_64 rng(5);
  const std::vector<Vec2> means{{1.0, 0.0}, {0.0, 2.0}, {-1.5, -1.0}, {2.5, 1.0}};
  std::vector<Eigen::Matrix2d> covariances;
  for (std::size_t i = 0; i < means.size(); ++i) covariances.push_back(randomSpd(rng, 2));
  JointGaussian joint = JointGaussian::fromBlocks(means, covariances);
  const RiccatiMap xi(CameraModel{}, {}, means);
  Eigen::MatrixXd P = joint.covariance();
  for (int k = 0; k < 5; ++k) P = xi.apply({Vec2(0.3 * k, -0.2 * k), 0.5 * k}, P);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (i != j) {
        const double off_diagonal = P.block(2 * i, 2 * j, 2, 2).cwiseAbs().maxCoeff();
        EXPECT_EQ(off_diagonal, 0.0);
      }
}

TEST(Kalman, DenseAndBlockImplementationsAgree) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> normal(0.0, 1.0);
  const std::vector<Vec2> means{{1.0, 0.0}, {0.0, 2.0}, {-1.5, -1.0}, {6.0, 1.0}};
  std::vector<Eigen::Matrix2d> covariances;
  for (std::size_t i = 0; i < means.size(); ++i) covariances.push_back(randomSpd(rng, 2));
  JointGaussian dense = JointGaussian::fromBlocks(means, covariances);
  BlockGaussian block(means, covariances);
  CameraModel camera;
  for (int k = 0; k < 6; ++k) {
    const Pose2 robot{Vec2(0.2 * k, 0.1 * k), 0.7 * k};
    std::vector<ObjectMeasurement> readings;
    for (const MeasurementNoise& noise : expectedNoise(camera, robot, block.means(), {})) {
      const Vec2 y = CameraModel::predictMeasurement(robot, means[noise.index]) +
                     Vec2(normal(rng), normal(rng)) * 0.05;
      readings.push_back({noise.index, y, noise.R});
    }
    ASSERT_FALSE(readings.empty());
    dense.update(robot, readings);
    block.update(robot, readings);
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT((dense.marginal(i) - block.marginal(i)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((dense.meanOf(i) - block.meanOf(i)).cwiseAbs().maxCoeff(), 1e-12);
  }
  // Object index 3 was never within range: prior kept exactly.
  EXPECT_EQ(block.marginal(3), covariances[3]);
  EXPECT_EQ(block.meanOf(3), means[3]);
}

TEST(Kalman, NoiseFreeReadingsPullTheMeanToTheTruth) {
  const Vec2 truth(1.2, 0.8);
  BlockGaussian belief({Vec2(0.5, 0.2)}, {Eigen::Matrix2d::Identity()});
  CameraModel camera;
  for (int k = 0; k < 10; ++k) {
    const Pose2 robot{Vec2(0.1 * k, 0.0), 0.3 * k};
    belief.update(robot, {{0, CameraModel::predictMeasurement(robot, truth),
                           camera.noiseCovariance(robot, belief.meanOf(0))}});
  }
  EXPECT_LT((belief.meanOf(0) - truth).norm(), 1e-3);
}

TEST(RiccatiMap, SingleShotDistanceIsAbout3_56mForEps1e3) {
  const CameraModel camera;
  EXPECT_NEAR(singleShotDistance(camera, 1e-3, std::nullopt), 3.56, 0.005);
  EXPECT_NEAR(singleShotDistance(camera, 1e-3, Eigen::Matrix2d::Identity()), 3.61, 0.005);
  // det after one shot from d is about (0.05 d)^4 with an uninformative prior.
  EXPECT_NEAR(singleShotCovariance(camera, 2.0, std::nullopt).determinant(), std::pow(0.1, 4), 1e-12);
}

TEST(SpdChecks, RejectNonSymmetricIndefiniteAndNonFiniteMatrices) {
  EXPECT_TRUE(isSymmetricPositiveDefinite(Eigen::Matrix2d::Identity()));
  EXPECT_FALSE(isSymmetricPositiveDefinite((Eigen::Matrix2d() << 1, 2, 2, 1).finished()));
  EXPECT_FALSE(isSymmetricPositiveDefinite((Eigen::Matrix2d() << 1, 0.1, 0, 1).finished()));
  EXPECT_FALSE(isSymmetricPositiveDefinite((Eigen::Matrix2d() << NAN, 0, 0, 1).finished()));
  EXPECT_FALSE(isSymmetricPositiveDefinite(Eigen::MatrixXd::Identity(2, 3)));
  try {
    BlockGaussian({Vec2(0, 0), Vec2(1, 1)},
                  {Eigen::Matrix2d::Identity(), (Eigen::Matrix2d() << 1, 2, 2, 1).finished()});
    FAIL() << "an indefinite block was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("object index 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not positive definite"), std::string::npos) << e.what();
  }
  EXPECT_THROW(JointGaussian(Eigen::VectorXd::Zero(3), Eigen::MatrixXd::Identity(3, 3)), std::invalid_argument);
}

TEST(SpdChecks, LoewnerOrderMatchesEigenvalues) {
  const Eigen::Matrix2d a = Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d b = (Eigen::Matrix2d() << 2.0, 0.5, 0.5, 1.5).finished();
  EXPECT_TRUE(isLoewnerLessEqual(a, b));
  EXPECT_FALSE(isLoewnerLessEqual(b, a));
  const Eigen::Matrix2d c = (Eigen::Matrix2d() << 3.0, 0.0, 0.0, 0.5).finished();  // incomparable
  EXPECT_FALSE(isLoewnerLessEqual(a, c));
  EXPECT_FALSE(isLoewnerLessEqual(c, a));
  EXPECT_EQ(isLoewnerLessEqual(Eigen::MatrixXd(a), Eigen::MatrixXd(b)), true);
  EXPECT_EQ(isLoewnerLessEqual(Eigen::MatrixXd(a), Eigen::MatrixXd(c)), false);
}

}  // namespace
}  // namespace rimp::estimation
