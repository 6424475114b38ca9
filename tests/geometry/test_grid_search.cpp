// The one grid breadth-first search (corridors, guide paths, grid distances).
#include "rimp/geometry/grid_search.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using rimp::geometry::Vec2;

const rimp::geometry::Polygon kSquare{{0, 0}, {4, 0}, {4, 4}, {0, 4}};

// A wall x in [1.8, 2.2] from y = 0 to 3: the way from west to east goes over its top.
bool free(const Vec2& p) { return !(p.x() > 1.8 && p.x() < 2.2 && p.y() < 3.0); }

TEST(GridSearch, FindsTheShortestFourConnectedPathAroundAWall) {
  const auto g = rimp::geometry::GridSpec::covering(kSquare, 0.2);
  EXPECT_EQ(g.nx, 20);
  const auto r = rimp::geometry::gridBreadthFirst(g, Vec2(1.1, 0.5), free, Vec2(2.9, 0.5));
  ASSERT_TRUE(r.reached_goal);
  const auto path = r.path();
  ASSERT_GE(path.size(), 2u);
  EXPECT_LT((path.front() - Vec2(1.1, 0.5)).norm(), 0.15);
  EXPECT_LT((path.back() - Vec2(2.9, 0.5)).norm(), 0.15);
  double top = 0.0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    EXPECT_TRUE(free(path[k]) || k == 0 || k + 1 == path.size());
    if (k > 0) {
      EXPECT_NEAR((path[k] - path[k - 1]).norm(), 0.2, 1e-9) << "4-connected";
    }
    top = std::max(top, path[k].y());
  }
  EXPECT_GT(top, 3.0);
  // Up 2.6, across 1.8 (9 cells), down 2.6: 13 + 9 + 13 = 35 steps.
  EXPECT_NEAR(r.distanceAt(Vec2(2.9, 0.5)), 35 * 0.2, 1e-9);
}

TEST(GridSearch, WithoutAGoalItGivesDistancesAndInfinityWhereUnreachable) {
  const auto g = rimp::geometry::GridSpec::covering(kSquare, 0.2);
  auto walled = [](const Vec2& p) { return !(p.x() > 1.8 && p.x() < 2.2); };  // a full wall
  const auto r = rimp::geometry::gridBreadthFirst(g, Vec2(0.5, 0.5), walled);
  EXPECT_FALSE(r.reached_goal);
  EXPECT_TRUE(r.path().empty());
  EXPECT_NEAR(r.distanceAt(Vec2(0.5, 1.3)), 0.8, 1e-9);
  EXPECT_TRUE(std::isinf(r.distanceAt(Vec2(3.5, 0.5))));
}

TEST(GridSearch, TheStartAndGoalCellsAreEnteredEvenWhenNotFree) {
  const auto g = rimp::geometry::GridSpec::covering(kSquare, 0.2);
  auto nothing = [](const Vec2&) { return false; };
  EXPECT_TRUE(rimp::geometry::gridBreadthFirst(g, Vec2(1.1, 1.1), nothing, Vec2(1.3, 1.1)).reached_goal);
  EXPECT_FALSE(rimp::geometry::gridBreadthFirst(g, Vec2(1.1, 1.1), nothing, Vec2(1.5, 1.1)).reached_goal);
  EXPECT_THROW(rimp::geometry::GridSpec::covering(kSquare, 0.0), std::invalid_argument);
}

}  // namespace
