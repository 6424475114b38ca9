// Negative information: moment matching of a Gaussian prior truncated by a miss.
#include "rimp/estimation/negative_information.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>

namespace {

using rimp::estimation::missedDetectionUpdate;

TEST(NegativeInformation, AMissOverHalfThePlaneMatchesTheTruncatedNormalMoments) {
  // sigma = 2 along x: not seen where x > 0 leaves the half-normal on x < 0:
  // mean -sigma sqrt(2/pi), variance sigma^2 (1 - 2/pi); y untouched.
  const Eigen::Matrix2d S = Eigen::Vector2d(4.0, 1.0).asDiagonal();
  const auto u = missedDetectionUpdate({1.0, 3.0}, S, [](const Eigen::Vector2d& p) { return p.x() > 1.0; }, 1.0, 201);
  ASSERT_TRUE(u.changed);
  EXPECT_NEAR(u.seen_mass, 0.5, 0.01);
  EXPECT_NEAR(u.mean.x(), 1.0 - 2.0 * std::sqrt(2.0 / M_PI), 0.02);
  EXPECT_NEAR(u.mean.y(), 3.0, 1e-9);
  EXPECT_NEAR(u.covariance(0, 0), 4.0 * (1.0 - 2.0 / M_PI), 0.03);
  EXPECT_NEAR(u.covariance(1, 1), 1.0, 0.01);
  EXPECT_NEAR(u.covariance(0, 1), 0.0, 1e-9);
}

TEST(NegativeInformation, AMissedDiskAroundTheMeanPushesNothingButWidensTheBelief) {
  const Eigen::Matrix2d S = Eigen::Matrix2d::Identity() * 0.25;
  const auto u =
      missedDetectionUpdate({0.0, 0.0}, S, [](const Eigen::Vector2d& p) { return p.norm() < 0.5; }, 1.0, 121);
  ASSERT_TRUE(u.changed);
  EXPECT_NEAR(u.mean.norm(), 0.0, 1e-6);  // symmetric: the mean stays
  EXPECT_GT(u.covariance.determinant(), S.determinant()) << "the object is somewhere else: less certain";
  EXPECT_NEAR(u.seen_mass, 1.0 - std::exp(-0.5), 0.01);  // chi^2_2 mass inside 1 sigma
}

TEST(NegativeInformation, TheModeOfARingLiesOnTheRingWhereTheMeanLiesInTheHole) {
  // A disk view around the mean leaves a ring; the view a little off-centre (towards -x) makes
  // its most probable point the nearest part of the ring on the far side (+x), just outside the
  // disk, while the moment-matched mean stays inside it.
  const Eigen::Matrix2d S = Eigen::Matrix2d::Identity() * 0.25;
  const Eigen::Vector2d c(-0.2, 0.0);
  auto disk = [&](const Eigen::Vector2d& p) { return (p - c).norm() < 0.6; };
  const auto u = missedDetectionUpdate({0.0, 0.0}, S, disk, 1.0, 121);
  ASSERT_TRUE(u.changed);
  EXPECT_TRUE(disk(u.mean)) << "the moment-matched mean is in the hole";
  EXPECT_FALSE(disk(u.mode)) << "the mode is where the object can be";
  EXPECT_GT(u.mode.x(), 0.3);
  EXPECT_NEAR((u.mode - c).norm(), 0.6, 0.1);
  // Nothing changed: the mode is the mean.
  const auto none = missedDetectionUpdate({1.0, 2.0}, S, [](const Eigen::Vector2d& p) { return p.x() > 100.0; });
  EXPECT_EQ(none.mode, Eigen::Vector2d(1.0, 2.0));
}

TEST(NegativeInformation, AnUnreliableDetectorRemovesLessAndNothingSeenChangesNothing) {
  const Eigen::Matrix2d S = Eigen::Matrix2d::Identity();
  auto east = [](const Eigen::Vector2d& p) { return p.x() > 0.0; };
  const auto sure = missedDetectionUpdate({0, 0}, S, east, 1.0);
  const auto weak = missedDetectionUpdate({0, 0}, S, east, 0.5);
  EXPECT_LT(weak.mean.x(), 0.0);
  EXPECT_GT(weak.mean.x(), sure.mean.x());
  const auto none = missedDetectionUpdate({0, 0}, S, [](const Eigen::Vector2d& p) { return p.x() > 100.0; });
  EXPECT_FALSE(none.changed);
  EXPECT_EQ(none.mean, Eigen::Vector2d(0, 0));
  // Everything was in view and nothing seen: a contradiction, not a truncation.
  const auto all = missedDetectionUpdate({0, 0}, S, [](const Eigen::Vector2d&) { return true; });
  EXPECT_FALSE(all.changed);
  EXPECT_THROW(missedDetectionUpdate({0, 0}, S, east, 0.0), std::invalid_argument);
}

}  // namespace
