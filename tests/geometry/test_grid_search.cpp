// The grid searches: breadth-first (corridors, grid distances) and cheapest path (guide paths).
#include "rimp/geometry/grid_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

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

// A wall x in [1.9, 2.1] across the square with a doorway y in [1.5, 2.5]: the distance to it.
double box(const Vec2& p, const Vec2& lo, const Vec2& hi) {
  return std::hypot(std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()}), std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()}));
}
double wallClearance(const Vec2& p) {
  return std::min(box(p, Vec2(1.9, 0.0), Vec2(2.1, 1.5)), box(p, Vec2(1.9, 2.5), Vec2(2.1, 4.0)));
}

TEST(GridSearch, TheCheapestPathWithInflationGoesThroughTheMiddleOfADoorway) {
  const auto g = rimp::geometry::GridSpec::covering(kSquare, 0.1);
  const double lethal = 0.3;
  const rimp::geometry::InflationCost inflation{10.0, 4.0, 0.6};
  auto cost = [&](const Vec2& p) { return inflation.at(wallClearance(p) - lethal); };
  // From low on the west side to low on the east side: the shortest path hugs the lower jamb.
  const auto r = rimp::geometry::gridCheapestPath(g, Vec2(0.55, 0.55), cost, Vec2(3.45, 0.55));
  ASSERT_TRUE(r.reached_goal);
  const auto path = r.path();
  double through = 1e9;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (k > 0 && k + 1 < path.size()) {
      EXPECT_GE(wallClearance(path[k]), lethal);
    }
    if (std::abs(path[k].x() - 2.0) < 0.15) through = std::min(through, wallClearance(path[k]));
    if (k > 0) {
      EXPECT_LE((path[k] - path[k - 1]).norm(), 0.1 * std::sqrt(2.0) + 1e-9) << "8-connected";
    }
  }
  // The doorway allows 0.5 m of clearance at its middle; cell centres lie on a 0.1 m grid.
  EXPECT_GE(through, 0.45);
  // Without inflation (weight 0) the same search is the plain shortest path: it clears the
  // jamb by no more than the lethal clearance plus a cell.
  const rimp::geometry::InflationCost none{0.0, 4.0, 0.6};
  auto plain = [&](const Vec2& p) { return none.at(wallClearance(p) - lethal); };
  const auto s = rimp::geometry::gridCheapestPath(g, Vec2(0.55, 0.55), plain, Vec2(3.45, 0.55));
  ASSERT_TRUE(s.reached_goal);
  double tight = 1e9;
  for (const auto& p : s.path())
    if (std::abs(p.x() - 2.0) < 0.15) tight = std::min(tight, wallClearance(p));
  EXPECT_LT(tight, lethal + 0.1);
}

TEST(GridSearch, TheCheapestPathTakesNoDiagonalPastABlockedCornerAndFailsWhenWalledOff) {
  const auto g = rimp::geometry::GridSpec::covering(kSquare, 1.0);  // 4 x 4 cells
  const double inf = std::numeric_limits<double>::infinity();
  // Cells (1, 0) and (0, 1) lethal: from (0, 0) the diagonal to (1, 1) would cut both corners.
  auto cost = [&](const Vec2& p) {
    const long ix = static_cast<long>(p.x()), iy = static_cast<long>(p.y());
    return ((ix == 1 && iy == 0) || (ix == 0 && iy == 1)) ? inf : 1.0;
  };
  EXPECT_FALSE(rimp::geometry::gridCheapestPath(g, Vec2(0.5, 0.5), cost, Vec2(1.5, 1.5)).reached_goal);
  auto open = [](const Vec2&) { return 1.0; };
  const auto r = rimp::geometry::gridCheapestPath(g, Vec2(0.5, 0.5), open, Vec2(3.5, 3.5));
  ASSERT_TRUE(r.reached_goal);
  EXPECT_EQ(r.path().size(), 4u);  // the diagonal
  EXPECT_NEAR(r.distanceAt(Vec2(3.5, 3.5)), 3.0 * std::sqrt(2.0), 1e-9);
}

TEST(GridSearch, InflationCostDecreasesFromTheLethalClearanceToOne) {
  const rimp::geometry::InflationCost c{10.0, 4.0, 0.6};
  EXPECT_TRUE(std::isinf(c.at(-0.01)));
  EXPECT_DOUBLE_EQ(c.at(0.0), 11.0);
  EXPECT_DOUBLE_EQ(c.at(0.6), 1.0);
  EXPECT_DOUBLE_EQ(c.at(2.0), 1.0);
  for (double b = 0.0; b < 0.6; b += 0.05) EXPECT_GT(c.at(b), c.at(b + 0.05));
  EXPECT_NEAR(c.at(0.5999999), 1.0, 1e-5);  // continuous at the radius
  const rimp::geometry::InflationCost linear{10.0, 0.0, 0.5};
  EXPECT_DOUBLE_EQ(linear.at(0.25), 6.0);
}

}  // namespace
