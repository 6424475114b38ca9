#include "rimp/sim/randomize.hpp"
#include "rimp/sim/simulator.hpp"

#include <gtest/gtest.h>

namespace {

rimp::scenario::ScenarioWithTruth room() {
  rimp::scenario::ScenarioWithTruth s;
  auto& k = s.knowledge;
  k.robot.initial_pose.position = {1.0, 1.0};
  k.workspace.boundary = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  rimp::scenario::ObjectPrior o;
  o.id = 1;
  o.radius = 0.2;
  o.mean = {5.0, 5.0};
  o.covariance << 0.25, 0.0, 0.0, 0.25;
  k.objects.push_back(o);
  k.task = "F grasp_1";
  s.truth.object_positions = {{1, {5.2, 4.9}}};
  rimp::scenario::UnknownObstacle rock;
  rock.name = "rock";
  rock.is_disk = true;
  rock.disk = {{7.0, 7.0}, 0.4};
  s.truth.unknown_obstacles.push_back(rock);
  return s;
}

}  // namespace

TEST(RandomizeTruth, SameSeedSameWorldAndDrawsFollowThePrior) {
  const auto s = room();
  const auto a = rimp::sim::randomizeTruth(s, 7);
  const auto b = rimp::sim::randomizeTruth(s, 7);
  const auto c = rimp::sim::randomizeTruth(s, 8);
  EXPECT_EQ(a.truth.object_positions[0].second, b.truth.object_positions[0].second);
  EXPECT_NE(a.truth.object_positions[0].second, c.truth.object_positions[0].second);
  EXPECT_NE(a.truth.unknown_obstacles[0].disk.center, s.truth.unknown_obstacles[0].disk.center);
  // The sample mean of many draws approaches the prior mean (std 0.5 / sqrt(200) ~ 0.035).
  rimp::geometry::Vec2 mean = rimp::geometry::Vec2::Zero();
  for (int seed = 0; seed < 200; ++seed) mean += rimp::sim::randomizeTruth(s, seed).truth.object_positions[0].second;
  mean /= 200.0;
  EXPECT_LT((mean - rimp::geometry::Vec2(5.0, 5.0)).norm(), 0.15);
  // Every draw is a world the simulator accepts.
  EXPECT_NO_THROW(rimp::sim::Simulator(a, 1));
}

TEST(RandomizeTruth, ImpossiblePriorIsReportedNotLooped) {
  auto s = room();
  s.knowledge.objects[0].mean = {-50.0, -50.0};  // every draw falls outside the workspace
  s.knowledge.objects[0].covariance << 1e-4, 0.0, 0.0, 1e-4;
  EXPECT_THROW(rimp::sim::randomizeTruth(s, 1), std::runtime_error);
}
