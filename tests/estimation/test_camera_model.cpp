#include "rimp/estimation/camera_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rimp::estimation {
namespace {

Polygon square(double x0, double y0, double x1, double y1) {
  return {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
}

TEST(CameraModel, VisibleOnlyWithinRangeAndFreeLineOfSight) {
  CameraModel camera;
  camera.range = 3.0;
  VisibilityMap map;
  map.polygons.push_back(square(1.0, -0.5, 1.5, 0.5));
  map.disks.push_back({Vec2(0.0, 2.0), 0.3});
  const Pose2 robot{Vec2(0.0, 0.0), 0.0};
  EXPECT_FALSE(camera.isVisible(robot, Vec2(2.5, 0.0), map));   // wall in between
  EXPECT_TRUE(camera.isVisible(robot, Vec2(2.5, 1.5), map));    // passes above the wall
  EXPECT_FALSE(camera.isVisible(robot, Vec2(0.0, 2.8), map));   // disk in between
  EXPECT_FALSE(camera.isVisible(robot, Vec2(-3.1, 0.0), map));  // out of range
  EXPECT_TRUE(camera.isVisible(robot, Vec2(-2.9, 0.0), map));
}

TEST(CameraModel, FieldOfViewIsCentredOnTheHeading) {
  CameraModel camera;
  camera.fov = M_PI / 2.0;
  const Pose2 robot{Vec2(0.0, 0.0), M_PI / 2.0};
  EXPECT_TRUE(camera.isVisible(robot, Vec2(0.3, 1.0), {}));
  EXPECT_FALSE(camera.isVisible(robot, Vec2(1.0, 0.0), {}));
  EXPECT_FALSE(camera.isVisible(robot, Vec2(0.0, -1.0), {}));
}

TEST(CameraModel, LineOfSightMayNotLeaveANonConvexBoundary) {
  // An L-shaped workspace: its reflex corner at (1, 1) blocks the diagonal view.
  VisibilityMap map;
  map.boundary = {Vec2(0, 0), Vec2(2, 0), Vec2(2, 1), Vec2(1, 1), Vec2(1, 2), Vec2(0, 2)};
  EXPECT_FALSE(isSegmentFree(map, Vec2(0.5, 1.8), Vec2(1.8, 0.5)));
  EXPECT_TRUE(isSegmentFree(map, Vec2(0.5, 1.5), Vec2(0.5, 0.5)));
  EXPECT_TRUE(isSegmentFree(map, Vec2(0.5, 0.5), Vec2(1.5, 0.5)));
  EXPECT_FALSE(isSegmentFree(map, Vec2(0.5, 0.5), Vec2(2.5, 0.5)));  // ends outside
}

TEST(CameraModel, NoiseIsFivePercentOfDistanceWithAFloor) {
  const CameraModel camera;
  const Pose2 robot{Vec2(0.0, 0.0), 1.0};
  EXPECT_NEAR(camera.noiseCovariance(robot, Vec2(3.0, 4.0))(0, 0), std::pow(0.25, 2), 1e-15);
  EXPECT_NEAR(camera.noiseCovariance(robot, Vec2(0.05, 0.0))(1, 1), 1e-4, 1e-15);  // floor 0.01
  EXPECT_EQ(camera.noiseCovariance(robot, Vec2(3.0, 4.0))(0, 1), 0.0);
}

TEST(CameraModel, PerAxisReadingScalesEachRobotFrameAxis) {
  CameraModel camera;
  camera.per_axis = true;
  const Pose2 robot{Vec2(0.0, 0.0), 0.0};
  const Eigen::Matrix2d R = camera.noiseCovariance(robot, Vec2(2.0, 0.0));
  EXPECT_NEAR(R(0, 0), std::pow(0.1, 2), 1e-15);
  EXPECT_NEAR(R(1, 1), std::pow(0.01, 2), 1e-15);  // y_y = 0: the floor
}

TEST(CameraModel, InvalidParametersAreRejectedWithTheirName) {
  CameraModel camera;
  camera.noise_floor = 0.0;
  try {
    camera.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("noise_floor"), std::string::npos);
  }
}

}  // namespace
}  // namespace rimp::estimation
