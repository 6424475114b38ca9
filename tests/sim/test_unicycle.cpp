#include "rimp/sim/unicycle.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rimp::sim {
namespace {

using geometry::Pose2;
using geometry::Vec2;

TEST(Unicycle, ArcMatchesClosedForm) {
  const Pose2 start{{1.0, 2.0}, 0.3};
  const double v = 0.4, omega = 0.5, t = 2.0;
  const Pose2 end = integrateUnicycle(start, v, omega, t);
  const double x = 1.0 + v / omega * (std::sin(0.3 + omega * t) - std::sin(0.3));
  const double y = 2.0 - v / omega * (std::cos(0.3 + omega * t) - std::cos(0.3));
  EXPECT_NEAR(end.position.x(), x, 1e-12);
  EXPECT_NEAR(end.position.y(), y, 1e-12);
  EXPECT_NEAR(end.psi, 0.3 + omega * t, 1e-12);
}

TEST(Unicycle, StraightMotionWithZeroTurnRate) {
  const Pose2 start{{-1.0, 0.5}, -2.0};
  const Pose2 end = integrateUnicycle(start, 0.3, 0.0, 1.5);
  EXPECT_NEAR(end.position.x(), -1.0 + 0.45 * std::cos(-2.0), 1e-15);
  EXPECT_NEAR(end.position.y(), 0.5 + 0.45 * std::sin(-2.0), 1e-15);
  EXPECT_DOUBLE_EQ(end.psi, -2.0);
}

TEST(Unicycle, TinyTurnRateIsContinuousWithStraightMotion) {
  const Pose2 start{{0.0, 0.0}, 1.0};
  const Pose2 straight = integrateUnicycle(start, 0.4, 0.0, 0.05);
  const Pose2 nearly = integrateUnicycle(start, 0.4, 1e-9, 0.05);
  // The arc bends away from the straight line by (v dt)(omega dt / 2) to first order; the
  // closed form v / omega (sin - sin) would lose ~1e-8 m to cancellation here.
  EXPECT_NEAR((straight.position - nearly.position).norm(), 0.4 * 0.05 * 1e-9 * 0.05 / 2, 1e-18);
}

TEST(Unicycle, FullCircleReturnsToStartAndHeadingWraps) {
  const Pose2 start{{3.0, -1.0}, 3.0};
  const Pose2 end = integrateUnicycle(start, 0.5, 1.0, 2.0 * M_PI);
  EXPECT_NEAR((end.position - start.position).norm(), 0.0, 1e-12);
  EXPECT_NEAR(end.psi, 3.0, 1e-12);
  const Pose2 half = integrateUnicycle(start, 0.0, 1.0, 1.0);  // 3 + 1 > pi wraps
  EXPECT_NEAR(half.psi, 4.0 - 2.0 * M_PI, 1e-12);
  EXPECT_EQ(half.position, start.position);  // turning in place does not move the centre
}

TEST(Unicycle, StepsComposeToOneLongArc) {
  Pose2 pose{{0.0, 0.0}, 0.0};
  for (int i = 0; i < 40; ++i) pose = integrateUnicycle(pose, 0.4, -0.7, 0.05);
  const Pose2 once = integrateUnicycle({{0.0, 0.0}, 0.0}, 0.4, -0.7, 2.0);
  EXPECT_NEAR((pose.position - once.position).norm(), 0.0, 1e-12);
  EXPECT_NEAR(pose.psi, once.psi, 1e-12);
}

}  // namespace
}  // namespace rimp::sim
