// The purging diffeomorphism h (reactive.md §2): golden values on the L-shaped obstacle, and
// the properties of h built by our own decomposition on random polygon worlds.
#include "random_worlds.hpp"
#include "rimp/reactive/convex_decomposition.hpp"
#include "rimp/reactive/diffeomorphism.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <random>

namespace rimp::reactive {
namespace {

nlohmann::json loadGolden(const std::string& name) {
  std::ifstream in(std::string(RIMP_SHARED_DATA) + "/" + name);
  if (!in) throw std::runtime_error("cannot open golden file " + name);
  return nlohmann::json::parse(in);
}
Vec2 vec(const nlohmann::json& j) { return Vec2(j[0].get<double>(), j[1].get<double>()); }
Polygon poly(const nlohmann::json& j) {
  Polygon p;
  for (const auto& v : j) p.push_back(vec(v));
  return p;
}

DiffeoParams goldenParams(const nlohmann::json& g) {
  DiffeoParams d;
  d.p = g["params"]["p"].get<int>();
  d.epsilon = g["params"]["epsilon"].get<double>();
  d.varepsilon = g["params"]["varepsilon"].get<double>();
  d.mu1 = g["params"]["mu1"].get<double>();
  d.mu2 = g["params"]["mu2"].get<double>();
  return d;
}

std::shared_ptr<const DiffeoMap> goldenMap(const nlohmann::json& g) {
  PolygonTree tree;
  tree.polygon = poly(g["obstacle_ccw"]);
  for (const auto& pj : g["pieces"]) {
    ConvexPiece piece;
    piece.role = pj["role"] == "root" ? PieceRole::kRoot : PieceRole::kChild;
    piece.vertices = poly(pj["vertices_ccw"]);
    piece.center = vec(pj["center"]);
    piece.depth = pj["depth"].get<int>();
    piece.collar = poly(pj["collar_ccw"]);
    if (piece.role == PieceRole::kRoot) {
      piece.disk_radius = pj["disk_radius"].get<double>();
    } else {
      piece.parent = pj["parent_index"].get<int>();
      const Vec2 v0 = vec(pj["adjacency_edge"][0]);  // rotate so e = [v0, v1] comes first
      auto it = std::find_if(piece.vertices.begin(), piece.vertices.end(),
                             [&](const Vec2& v) { return (v - v0).norm() < 1e-12; });
      std::rotate(piece.vertices.begin(), it, piece.vertices.end());
      EXPECT_LT((piece.vertices[1] - vec(pj["adjacency_edge"][1])).norm(), 1e-12);
    }
    tree.pieces.push_back(piece);
  }
  return DiffeoMap::fromTrees(poly(g["params"]["workspace"]), {tree}, 0.0, goldenParams(g));
}

Eigen::Matrix2d finiteDifferenceJacobian(const DiffeoMap& map, const Vec2& x, double step) {
  Eigen::Matrix2d J;
  for (int k = 0; k < 2; ++k) {
    Vec2 d = Vec2::Zero();
    d[k] = step;
    J.col(k) = (map.map(x + d) - map.map(x - d)) / (2.0 * step);
  }
  return J;
}

TEST(DiffeoGolden, HAndJacobianMatchTheLShapedReference) {
  const auto g = loadGolden("diffeo_L_golden.json");
  const auto map = goldenMap(g);
  const double tol = g["tolerance"].get<double>();
  for (const auto& e : g["evaluations"]) {
    const Vec2 x = vec(e["x"]);
    const auto ev = map->evaluate(x, 2);
    EXPECT_TRUE(ev.valid);
    EXPECT_LT((ev.h - vec(e["h"])).norm(), tol) << "x = " << x.transpose() << " h = " << ev.h.transpose();
    Eigen::Matrix2d ref;
    ref << e["Dh_rows"][0][0].get<double>(), e["Dh_rows"][0][1].get<double>(),
        e["Dh_rows"][1][0].get<double>(), e["Dh_rows"][1][1].get<double>();
    EXPECT_LT((ev.Dh - ref).cwiseAbs().maxCoeff(), tol) << "x = " << x.transpose() << "\n" << ev.Dh;
    EXPECT_NEAR(ev.Dh.determinant(), e["det_Dh"].get<double>(), tol);
  }
}

TEST(DiffeoGolden, SecondDerivativesMatchFiniteDifferencesOfTheJacobian) {
  const auto map = goldenMap(loadGolden("diffeo_L_golden.json"));
  for (const Vec2& x : {Vec2(2.0, 1.5), Vec2(3.5, 0.5), Vec2(-0.5, 1.5), Vec2(2.0, -0.3)}) {
    const auto ev = map->evaluate(x, 2);
    const double s = 1e-5;
    for (int k = 0; k < 2; ++k) {
      Vec2 d = Vec2::Zero();
      d[k] = s;
      const Eigen::Matrix2d dJ = (map->evaluate(x + d, 1).Dh - map->evaluate(x - d, 1).Dh) / (2 * s);
      for (int m = 0; m < 2; ++m) {
        EXPECT_NEAR(ev.D2h[m](0, k), dJ(m, 0), 1e-5 * (1.0 + std::abs(dJ(m, 0))));
        EXPECT_NEAR(ev.D2h[m](1, k), dJ(m, 1), 1e-5 * (1.0 + std::abs(dJ(m, 1))));
      }
    }
  }
}

TEST(DiffeoGolden, RejectsNonConvexCollarWithMessage) {
  auto g = loadGolden("diffeo_L_golden.json");
  g["pieces"][1]["collar_ccw"] = nlohmann::json::array({{0, 0}, {4, 0}, {1, 1}, {0, 4}});
  try {
    goldenMap(g);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("collar"), std::string::npos) << e.what();
  }
}

TEST(ConvexDecomposition, HertelMehlhornPiecesAreConvexAndTileThePolygon) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Polygon p = testing::randomStarPolygon(rng, Vec2(0, 0), 1.0, 3.0, 5 + trial % 10);
    const auto pieces = hertelMehlhorn(p);
    double area = 0.0;
    for (const auto& idx : pieces) {
      Polygon q;
      for (int i : idx) q.push_back(p[i]);
      EXPECT_TRUE(isConvexCcw(q, 1e-12));
      area += geometry::signedArea(q);
    }
    EXPECT_NEAR(area, geometry::signedArea(p), 1e-9 * geometry::signedArea(p));
    EXPECT_LE(pieces.size(), p.size() - 2);  // never more than the triangles
  }
}

TEST(ConvexDecomposition, LShapeNeedsTwoPieces) {
  const Polygon L{{0, 0}, {3, 0}, {3, 1}, {1, 1}, {1, 3}, {0, 3}};
  EXPECT_EQ(hertelMehlhorn(L).size(), 2u);
}

TEST(DiffeoBuild, ClosedLoopLShapeGivesTwoPiecesAndADiskInsideTheRoot) {
  const Polygon L{{4, 2}, {7, 2}, {7, 3}, {5, 3}, {5, 6}, {4, 6}};
  const Polygon ws{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  const auto map = DiffeoMap::build(ws, {L}, 0.25, DiffeoParams{});
  ASSERT_EQ(map->trees().size(), 1u);
  const auto& tree = map->trees()[0];
  EXPECT_EQ(tree.pieces.size(), 2u);
  EXPECT_FALSE(tree.touches_boundary);
  const Disk d = tree.modelDisk();
  EXPECT_GT(d.radius, 0.0);
  EXPECT_TRUE(geometry::contains(tree.pieces.back().vertices, d.center));
}

// Polygons crossing the workspace boundary are clipped and purged into the wall.
class DiffeoWallWorlds : public ::testing::TestWithParam<int> {};

TEST_P(DiffeoWallWorlds, PolygonCrossingTheWallIsPurgedIntoItSmoothly) {
  std::mt19937_64 rng(4000 + GetParam());
  const Polygon ws{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  // A non-convex polygon centred on the bottom wall (it crosses it), and one inside.
  const Polygon wall = testing::randomStarPolygon(rng, Vec2(3.0 + GetParam() % 4, 0.0), 0.8, 2.0, 8);
  const Polygon inner = testing::randomStarPolygon(rng, Vec2(6.5, 6.5), 0.5, 1.2, 7);
  const auto map = DiffeoMap::build(ws, {wall, inner}, 0.25, DiffeoParams{});
  int purged = 0;
  for (const auto& t : map->trees()) {
    if (!t.touches_boundary) continue;
    ++purged;
    EXPECT_EQ(t.pieces.back().role, PieceRole::kPurgedRoot);
    // The obstacle boundary maps onto the wall: just outside its edges, h(x) is near ∂W.
    const Polygon& P = t.polygon;
    for (std::size_t i = 0; i < P.size(); ++i) {
      const Vec2 a = P[i], b = P[(i + 1) % P.size()];
      if (geometry::distanceToBoundary(ws, 0.5 * (a + b)) < 1e-9) continue;  // on the wall
      const Vec2 n = Vec2((b - a).y(), -(b - a).x()).normalized();
      const Vec2 x = 0.5 * (a + b) + 1e-7 * n;
      if (map->insideObstacle(x)) continue;
      EXPECT_LT(geometry::distanceToBoundary(ws, map->map(x)), 1e-3) << x.transpose();
    }
  }
  EXPECT_EQ(purged, 1);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  int checked = 0, moved = 0;
  while (checked < 300) {
    const Vec2 x(u(rng), u(rng));
    bool near = map->insideObstacle(x) || geometry::distanceToBoundary(ws, x) < 0.05;
    for (const auto& t : map->trees()) near = near || geometry::distanceToBoundary(t.polygon, x) < 0.02;
    if (near) continue;
    const auto ev = map->evaluate(x, 1);
    ASSERT_TRUE(ev.valid);
    const Eigen::Matrix2d fd = finiteDifferenceJacobian(*map, x, 1e-6);
    EXPECT_LT((ev.Dh - fd).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + ev.Dh.cwiseAbs().maxCoeff())) << x.transpose();
    EXPECT_GT(ev.Dh.determinant(), 0.0) << x.transpose();
    // h keeps the model space inside the workspace.
    EXPECT_GE(-geometry::signedDistance(ws, ev.h), -1e-9) << x.transpose();
    moved += (ev.h - x).norm() > 1e-9 ? 1 : 0;
    ++checked;
  }
  EXPECT_GT(moved, 0);
}

INSTANTIATE_TEST_SUITE_P(Seeds, DiffeoWallWorlds, ::testing::Range(0, 6));

// Properties on seeded random worlds of non-convex familiar polygons.
class DiffeoRandomWorlds : public ::testing::TestWithParam<int> {};

TEST_P(DiffeoRandomWorlds, JacobianMatchesFiniteDifferencesAndIsOrientationPreserving) {
  std::mt19937_64 rng(1000 + GetParam());
  const auto world = testing::randomFamiliarWorld(rng, 3);
  const auto map = DiffeoMap::build(world.workspace, world.familiar, world.radius, DiffeoParams{});
  int checked = 0, in_collar = 0;
  std::uniform_real_distribution<double> ux(0.0, world.size);
  while (checked < 300) {
    const Vec2 x(ux(rng), ux(rng));
    if (map->insideObstacle(x) || geometry::distanceToBoundary(world.workspace, x) < 0.05) continue;
    // Stay off the obstacle boundary, where h is singular at its vertices.
    bool near = false;
    for (const auto& t : map->trees()) near = near || geometry::distanceToBoundary(t.polygon, x) < 0.02;
    if (near) continue;
    const auto ev = map->evaluate(x, 1);
    ASSERT_TRUE(ev.valid);
    const Eigen::Matrix2d fd = finiteDifferenceJacobian(*map, x, 1e-6);
    const double scale = 1.0 + ev.Dh.cwiseAbs().maxCoeff();
    EXPECT_LT((ev.Dh - fd).cwiseAbs().maxCoeff(), 1e-6 * scale) << "x = " << x.transpose();
    EXPECT_GT(ev.Dh.determinant(), 0.0) << "x = " << x.transpose();
    if ((ev.h - x).norm() > 1e-12) ++in_collar;
    ++checked;
  }
  EXPECT_GT(in_collar, 0);  // the sample reached some collars (the test is not vacuous)
}

TEST_P(DiffeoRandomWorlds, IdentityOutsideEveryCollar) {
  std::mt19937_64 rng(2000 + GetParam());
  const auto world = testing::randomFamiliarWorld(rng, 3);
  const auto map = DiffeoMap::build(world.workspace, world.familiar, world.radius, DiffeoParams{});
  std::uniform_real_distribution<double> ux(0.0, world.size);
  int outside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec2 x(ux(rng), ux(rng));
    bool in_any = false;
    for (const auto& t : map->trees()) {
      for (const auto& piece : t.pieces) in_any = in_any || geometry::contains(piece.collar, x);
    }
    if (in_any) continue;
    ++outside;
    const auto ev = map->evaluate(x, 1);
    EXPECT_EQ(ev.h, x);
    EXPECT_EQ(ev.Dh, Eigen::Matrix2d::Identity());
  }
  EXPECT_GT(outside, 100);
}

TEST_P(DiffeoRandomWorlds, RootBoundaryMapsOntoTheModelDisk) {
  std::mt19937_64 rng(3000 + GetParam());
  const auto world = testing::randomFamiliarWorld(rng, 3);
  const auto map = DiffeoMap::build(world.workspace, world.familiar, world.radius, DiffeoParams{});
  int tested = 0;
  for (const auto& tree : map->trees()) {
    if (tree.touches_boundary) continue;
    const Disk disk = tree.modelDisk();
    // Points just outside the obstacle boundary map to just outside the disk: their image
    // approaches ∂disk as the point approaches ∂obstacle.
    const Polygon& P = tree.polygon;
    for (std::size_t i = 0; i < P.size(); ++i) {
      const Vec2 a = P[i], b = P[(i + 1) % P.size()];
      const Vec2 n = Vec2((b - a).y(), -(b - a).x()).normalized();  // outward (CCW polygon)
      for (double s : {0.3, 0.5, 0.7}) {
        const Vec2 x = a + s * (b - a) + 1e-7 * n;
        if (map->insideObstacle(x)) continue;
        const double r = (map->map(x) - disk.center).norm();
        EXPECT_NEAR(r, disk.radius, 1e-4) << "tree point " << x.transpose();
        ++tested;
      }
    }
  }
  EXPECT_GT(tested, 0);
}

INSTANTIATE_TEST_SUITE_P(Seeds, DiffeoRandomWorlds, ::testing::Range(0, 6));

}  // namespace
}  // namespace rimp::reactive
