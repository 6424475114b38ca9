// Range scanner, camera and recognition of recognizable polygons.
#include "rimp/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include "sim_fixtures.hpp"

namespace rimp::sim {
namespace {

using geometry::Vec2;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Ray against an axis-aligned box (slab method), written independently of the library.
double rayBox(const Vec2& o, const Vec2& d, const Vec2& lo, const Vec2& hi) {
  double t0 = 0.0, t1 = kInf;
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return kInf;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : kInf;
}

double rayCircle(const Vec2& o, const Vec2& d, const Vec2& c, double r) {
  const Vec2 f = o - c;
  const double b = f.dot(d), disc = b * b - (f.squaredNorm() - r * r);
  if (disc < 0.0) return kInf;
  const double t = -b - std::sqrt(disc);
  return t >= 0.0 ? t : kInf;
}

// Distance to the walls of the room [0, w] x [0, h] from inside.
double rayRoom(const Vec2& o, const Vec2& d, double w, double h) {
  double t = kInf;
  if (d.x() > 1e-15) t = std::min(t, (w - o.x()) / d.x());
  if (d.x() < -1e-15) t = std::min(t, -o.x() / d.x());
  if (d.y() > 1e-15) t = std::min(t, (h - o.y()) / d.y());
  if (d.y() < -1e-15) t = std::min(t, -o.y() / d.y());
  return t;
}

std::optional<ObjectMeasurement> measurementOf(const Simulator& sim, int id) {
  for (const auto& m : sim.cameraMeasurements())
    if (m.object_id == id) return m;
  return std::nullopt;
}

TEST(Scanner, NoiseFreeRangesMatchAnalyticDistancesToEveryObstacleKind) {
  auto s = test::room(10.0, 10.0, {3.0, 5.0}, 0.3);
  s.knowledge.sensor.range = 6.0;
  test::addUnknownDisk(s, "rock", {6.0, 6.0}, 0.6);
  test::addObject(s, 1, 0.3, {2.0, 3.0});
  test::addKnown(s, "box", test::square({3.0, 8.0}, 0.5));
  test::addRecognizable(s, "shelf", test::square({0.9, 6.0}, 0.4));
  Simulator sim(s, 1);
  const LaserScan scan = sim.scan();
  ASSERT_EQ(scan.ranges.size(), 101u);
  EXPECT_NEAR(scan.angle_min, -M_PI * 100.0 / 101.0, 1e-15);
  EXPECT_DOUBLE_EQ(scan.angles[50], 0.0);  // one ray straight ahead
  EXPECT_NEAR(scan.angle_increment, 2.0 * M_PI / 101, 1e-15);
  EXPECT_EQ(scan.range_max, 6.0);
  const Vec2 o(3.0, 5.0);
  int hits_on_obstacles = 0;
  for (std::size_t j = 0; j < scan.ranges.size(); ++j) {
    const double a = 0.3 + scan.angles[j];
    const Vec2 d(std::cos(a), std::sin(a));
    const double obstacles = std::min({rayCircle(o, d, {6.0, 6.0}, 0.6), rayCircle(o, d, {2.0, 3.0}, 0.3),
                                       rayBox(o, d, {2.5, 7.5}, {3.5, 8.5}),
                                       rayBox(o, d, {0.5, 5.6}, {1.3, 6.4})});
    if (obstacles < rayRoom(o, d, 10.0, 10.0)) ++hits_on_obstacles;
    const double expected = std::min({obstacles, rayRoom(o, d, 10.0, 10.0), 6.0});
    EXPECT_NEAR(scan.ranges[j], expected, 1e-9) << "ray " << j;
  }
  EXPECT_GT(hits_on_obstacles, 20);  // the obstacles really were in the rays' way
}

TEST(Scanner, LimitedFieldOfViewIsCentredOnTheHeading) {
  auto s = test::room(10.0, 10.0, {5.0, 5.0}, M_PI / 2);
  s.knowledge.sensor.range = 10.0;
  s.knowledge.sensor.fov = M_PI;
  s.knowledge.sensor.rays = 5;
  test::addUnknownDisk(s, "rock", {2.0, 5.0}, 0.5);  // left of the robot: on the pi/2 ray
  Simulator sim(s, 1);
  const LaserScan scan = sim.scan();
  ASSERT_EQ(scan.ranges.size(), 5u);
  EXPECT_DOUBLE_EQ(scan.angles.front(), -M_PI / 2);
  EXPECT_DOUBLE_EQ(scan.angles.back(), M_PI / 2);
  EXPECT_NEAR(scan.ranges[0], 5.0, 1e-9);                  // world heading 0: wall x = 10
  EXPECT_NEAR(scan.ranges[1], 5.0 * std::sqrt(2.0), 1e-9);  // corner (10, 10)
  EXPECT_NEAR(scan.ranges[2], 5.0, 1e-9);                  // wall y = 10
  EXPECT_NEAR(scan.ranges[4], 2.5, 1e-9);                  // the rock at (2, 5)
}

TEST(Scanner, RaysThatHitNothingReportTheMaximumRange) {
  Simulator sim(test::room(20.0, 20.0, {10.0, 10.0}), 1);
  for (double r : sim.scan().ranges) EXPECT_EQ(r, 3.0);
}

TEST(Scanner, RangeNoiseHasTheConfiguredStandardDeviation) {
  auto s = test::room(6.0, 6.0, {3.0, 3.0});
  s.knowledge.sensor.range = 10.0;
  s.knowledge.sensor.scan_noise_std = 0.02;
  Simulator sim(s, 5);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 40; ++k) {
    const LaserScan scan = sim.scan();
    for (std::size_t j = 0; j < scan.ranges.size(); ++j) {
      const double a = scan.pose.psi + scan.angles[j];
      const double e = scan.ranges[j] - rayRoom({3.0, 3.0}, {std::cos(a), std::sin(a)}, 6.0, 6.0);
      sum += e;
      sum2 += e * e;
      ++n;
    }
    sim.step();
  }
  const double mean = sum / n;
  const double stddev = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(stddev, 0.02, 0.002);
  EXPECT_NEAR(mean, 0.0, 4 * 0.02 / std::sqrt(n));
}

TEST(Camera, ObjectInRangeAndInSightIsMeasuredWithItsCovariance) {
  auto s = test::room();
  test::addObject(s, 1, 0.2, {4.0, 5.0});  // 2 m ahead: sigma = 0.05 * 2 = 0.1
  Simulator sim(s, 3);
  const auto m = measurementOf(sim, 1);
  ASSERT_TRUE(m);
  EXPECT_TRUE(m->covariance.isApprox(0.01 * Eigen::Matrix2d::Identity(), 1e-12));
  EXPECT_LT((m->y - Vec2(2.0, 0.0)).norm(), 0.5);  // within 5 sigma
}

TEST(Camera, ObjectOutOfRangeIsNotMeasured) {
  auto s = test::room();
  test::addObject(s, 1, 0.2, {5.5, 5.0});  // 3.5 m > range 3
  test::addObject(s, 2, 0.2, {4.9, 5.0});  // 2.9 m
  Simulator sim(s, 3);
  EXPECT_FALSE(measurementOf(sim, 1));
  EXPECT_TRUE(measurementOf(sim, 2));
}

TEST(Camera, ObjectBehindAnObstacleIsNotMeasured) {
  struct Case {
    std::string what;
    std::function<void(scenario::ScenarioWithTruth&)> add;
  };
  const std::vector<Case> cases = {
      {"unknown disk", [](auto& s) { test::addUnknownDisk(s, "rock", {3.3, 5.0}, 0.3); }},
      {"unknown polygon",
       [](auto& s) { test::addUnknownPolygon(s, "crate", test::square({3.3, 5.0}, 0.3)); }},
      {"known polygon", [](auto& s) { test::addKnown(s, "box", test::square({3.3, 5.0}, 0.3)); }},
      {"recognizable polygon",
       [](auto& s) { test::addRecognizable(s, "shelf", test::square({3.3, 5.0}, 0.3)); }},
      {"another movable object", [](auto& s) { test::addObject(s, 2, 0.2, {3.3, 5.0}); }},
  };
  for (const auto& c : cases) {
    auto s = test::room();
    test::addObject(s, 1, 0.2, {4.5, 5.0});
    test::addObject(s, 5, 0.2, {2.0, 7.0});  // in the open: stays visible
    c.add(s);
    Simulator sim(s, 3);
    EXPECT_FALSE(measurementOf(sim, 1)) << c.what;
    EXPECT_TRUE(measurementOf(sim, 5)) << c.what;
  }
  auto open = test::room();
  test::addObject(open, 1, 0.2, {4.5, 5.0});
  EXPECT_TRUE(measurementOf(Simulator(open, 3), 1));  // same object, nothing in between
}

TEST(Camera, ObjectOutsideTheFieldOfViewIsNotMeasured) {
  auto s = test::room(10.0, 10.0, {2.0, 5.0}, 0.0);
  s.knowledge.sensor.fov = M_PI / 2;
  test::addObject(s, 1, 0.2, {0.8, 5.0});  // behind
  const auto at = [](double degrees, double d) {
    return Vec2(2.0 + d * std::cos(degrees * M_PI / 180), 5.0 + d * std::sin(degrees * M_PI / 180));
  };
  test::addObject(s, 2, 0.2, at(40.0, 1.2));  // inside +-45 degrees
  test::addObject(s, 3, 0.2, at(55.0, 2.0));  // outside (and not occluded by object 2)
  Simulator sim(s, 3);
  EXPECT_FALSE(measurementOf(sim, 1));
  EXPECT_TRUE(measurementOf(sim, 2));
  EXPECT_FALSE(measurementOf(sim, 3));
  // Turning towards object 3 brings it into view.
  sim.setCommand(0.0, 1.0);
  for (int i = 0; i < 10; ++i) sim.step();  // psi = 0.5 rad
  EXPECT_TRUE(measurementOf(sim, 3));
}

TEST(Camera, NoiseStandardDeviationIsFivePercentOfDistance) {
  auto s = test::room();
  test::addObject(s, 1, 0.2, {4.0, 5.0});  // d = 2: sigma = 0.1
  Simulator sim(s, 11);
  const int n = 3000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), sum2 = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    const auto m = measurementOf(sim, 1);
    ASSERT_TRUE(m);
    const Eigen::Vector2d e = m->y - Vec2(2.0, 0.0);
    sum += e;
    sum2 += e.cwiseProduct(e);
    sim.step();  // the robot stands still: new noise every step
  }
  const Eigen::Vector2d mean = sum / n;
  const Eigen::Vector2d var = sum2 / n - mean.cwiseProduct(mean);
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(std::sqrt(var[a]), 0.1, 0.01) << "axis " << a;
    EXPECT_NEAR(mean[a], 0.0, 4 * 0.1 / std::sqrt(n)) << "axis " << a;
  }
}

TEST(Camera, NoiseFloorAppliesClose) {
  auto s = test::room();
  s.knowledge.sensor.noise_floor = 0.05;
  test::addObject(s, 1, 0.2, {2.5, 5.0});  // d = 0.5: 0.05 * 0.5 = 0.025 < floor
  Simulator sim(s, 3);
  const auto m = measurementOf(sim, 1);
  ASSERT_TRUE(m);
  EXPECT_TRUE(m->covariance.isApprox(0.0025 * Eigen::Matrix2d::Identity(), 1e-12));
}

TEST(Camera, PerAxisNoiseReadsFivePercentOfEachRobotFrameCoordinate) {
  auto s = test::room();
  s.knowledge.sensor.per_axis_noise = true;
  test::addObject(s, 1, 0.2, {4.0, 5.5});  // robot frame (2, 0.5): sigma = (0.1, 0.025)
  Simulator sim(s, 13);
  const auto m = measurementOf(sim, 1);
  ASSERT_TRUE(m);
  EXPECT_NEAR(m->covariance(0, 0), 0.01, 1e-12);
  EXPECT_NEAR(m->covariance(1, 1), 0.025 * 0.025, 1e-12);
  EXPECT_EQ(m->covariance(0, 1), 0.0);
  const int n = 2000;
  Eigen::Vector2d sum2 = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d e = measurementOf(sim, 1)->y - Vec2(2.0, 0.5);
    sum2 += e.cwiseProduct(e);
    sim.step();
  }
  EXPECT_NEAR(std::sqrt(sum2[0] / n), 0.1, 0.01);
  EXPECT_NEAR(std::sqrt(sum2[1] / n), 0.025, 0.0025);
}

TEST(Camera, MeasurementIsInTheRobotFrame) {
  auto s = test::room(10.0, 10.0, {5.0, 5.0}, M_PI / 2);
  s.knowledge.sensor.noise_fraction = 0.0;
  s.knowledge.sensor.noise_floor = 0.0;
  test::addObject(s, 1, 0.2, {5.0, 7.0});  // straight ahead
  test::addObject(s, 2, 0.2, {4.0, 5.0});  // to the robot's left
  test::addObject(s, 3, 0.2, {6.5, 4.0});  // behind and to the right
  Simulator sim(s, 3);
  const auto m1 = measurementOf(sim, 1), m2 = measurementOf(sim, 2), m3 = measurementOf(sim, 3);
  ASSERT_TRUE(m1 && m2 && m3);
  EXPECT_NEAR((m1->y - Vec2(2.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m2->y - Vec2(0.0, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m3->y - Vec2(-1.0, -1.5)).norm(), 0.0, 1e-12);
}

double distanceToSquare(const Vec2& p, const Vec2& centre, double half) {
  const Vec2 d = ((p - centre).cwiseAbs() - Vec2::Constant(half)).cwiseMax(0.0);
  return d.norm();
}

TEST(Recognition, PolygonIsReportedOnceWhenItComesIntoRangeAndNotBefore) {
  auto s = test::room(20.0, 10.0, {2.0, 5.0}, 0.0);
  test::addRecognizable(s, "shelf", test::square({9.0, 5.0}, 0.5));
  Simulator sim(s, 1);
  EXPECT_TRUE(sim.newlyRecognized().empty());
  sim.setCommand(0.4, 0.0);
  int reported_at = -1, reports = 0;
  double previous_distance = kInf;
  for (int k = 1; k <= 250; ++k) {
    sim.step();
    const double distance = distanceToSquare(sim.robotState().pose.position, {9.0, 5.0}, 0.5);
    const auto fresh = sim.newlyRecognized();
    if (!fresh.empty()) {
      ++reports;
      reported_at = k;
      ASSERT_EQ(fresh.size(), 1u);
      EXPECT_EQ(fresh[0].name, "shelf");
      EXPECT_EQ(fresh[0].vertices.size(), 4u);
      EXPECT_EQ(fresh[0].step, static_cast<std::uint64_t>(k));
      EXPECT_LE(distance, 3.0 + 1e-9);           // in range now
      EXPECT_GT(previous_distance, 3.0 - 1e-9);  // was not in range one step earlier
    }
    if (reported_at < 0) {
      EXPECT_TRUE(sim.recognizedPolygons().empty()) << "step " << k;
    }
    previous_distance = distance;
  }
  EXPECT_EQ(reports, 1);
  EXPECT_GT(reported_at, 170);
  ASSERT_EQ(sim.recognizedPolygons().size(), 1u);
  EXPECT_EQ(sim.summary().recognized, std::vector<std::string>{"shelf"});
}

TEST(Recognition, PolygonHiddenBehindAKnownWallIsNotRecognized) {
  auto s = test::room(10.0, 10.0, {2.0, 5.0}, 0.0);
  test::addKnown(s, "wall", {{3.0, 2.0}, {3.2, 2.0}, {3.2, 8.0}, {3.0, 8.0}});
  test::addRecognizable(s, "shelf", test::square({4.0, 5.0}, 0.3));  // 1.7 m away, behind it
  test::addRecognizable(s, "cart", test::square({1.0, 7.0}, 0.3));   // in the open
  Simulator sim(s, 1);
  const auto fresh = sim.newlyRecognized();
  ASSERT_EQ(fresh.size(), 1u);
  EXPECT_EQ(fresh[0].name, "cart");
  EXPECT_EQ(fresh[0].step, 0u);
  sim.step();
  EXPECT_TRUE(sim.newlyRecognized().empty());
  EXPECT_EQ(sim.recognizedPolygons().size(), 1u);
}

TEST(Recognition, SmallPolygonBetweenRaysIsRecognizedByItsNearestPoint) {
  auto s = test::room(10.0, 10.0, {2.0, 5.0}, 0.0);
  s.knowledge.sensor.rays = 4;  // rays at -135, -45, 45, 135 degrees
  test::addRecognizable(s, "post", test::square({3.5, 5.0}, 0.1));  // straight ahead, 1.4 m
  Simulator sim(s, 1);
  ASSERT_EQ(sim.newlyRecognized().size(), 1u);
}

}  // namespace
}  // namespace rimp::sim
