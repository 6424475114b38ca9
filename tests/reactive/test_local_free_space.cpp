// LocalFreeSpace (reactive.md §1) against the golden scan of local_free_space_golden.json and
// the properties the guarantees rest on.
#include "kinematic_world.hpp"
#include "rimp/reactive/local_free_space.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <random>

namespace rimp::reactive {
namespace {

using testing::KinematicWorld;

nlohmann::json loadGolden(const std::string& name) {
  std::ifstream in(std::string(RIMP_SHARED_DATA) + "/" + name);
  if (!in) throw std::runtime_error("cannot open golden file " + name);
  return nlohmann::json::parse(in);
}

Vec2 vec(const nlohmann::json& j) { return Vec2(j[0].get<double>(), j[1].get<double>()); }

Polygon box(const Vec2& lo, const Vec2& hi) {
  return {lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())};
}

struct GoldenCase {
  KinematicWorld world;
  Pose2 pose;
  double radius{0.0};
  Scan scan;
  Vec2 goal;
  nlohmann::json expected;
  double tol{0.0};
};

GoldenCase goldenCase() {
  const auto g = loadGolden("local_free_space_golden.json");
  GoldenCase c;
  c.world.workspace = box(vec(g["workspace_box"][0]), vec(g["workspace_box"][1]));
  for (const auto& sq : g["square_obstacles"]) c.world.polygons.push_back(box(vec(sq[0]), vec(sq[1])));
  c.pose.position = Vec2(g["robot"]["x"].get<double>(), g["robot"]["y"].get<double>());
  c.pose.psi = g["robot"]["psi"].get<double>();
  c.radius = g["robot"]["radius"].get<double>();
  const int n = g["scan"]["rays"].get<int>();
  const double a0 = g["scan"]["angle_min"].get<double>();
  const double a1 = g["scan"]["angle_max"].get<double>();
  std::vector<double> angles(n);
  // angle_min .. angle_max inclusive (the golden scan repeats the ray at -pi / +pi).
  for (int i = 0; i < n; ++i) angles[i] = a0 + (a1 - a0) * i / (n - 1);
  // A duplicated end ray would not be a strictly increasing angle: drop it (same direction).
  if (std::abs(a1 - a0 - 2.0 * 3.14159265358979323846) < 1e-9) angles.pop_back();
  c.scan = c.world.scan(c.pose, angles, g["scan"]["range_max"].get<double>());
  c.goal = vec(g["goal"]);
  c.expected = g["expected"];
  c.tol = g["tolerance"].get<double>();
  return c;
}

TEST(LocalFreeSpaceGolden, ProjectionsMatchReferenceWithinTolerance) {
  const GoldenCase c = goldenCase();
  // The reference is the cited construction: minima on the rays, no sub-ray refinement.
  LocalFreeSpaceOptions cited;
  cited.refine_minima = false;
  const auto lf = LocalFreeSpace::fromScan(c.pose, c.scan, c.radius, cited);
  ASSERT_FALSE(lf.empty());
  EXPECT_NEAR(lf.minRange(), c.expected["min_range"].get<double>(), c.tol);
  const Vec2 full = lf.project(c.goal);
  const Vec2 heading = lf.projectOnRay(Vec2(std::cos(c.pose.psi), std::sin(c.pose.psi)), c.goal);
  const Vec2 segment = lf.projectOnSegmentTo(c.goal, c.goal);
  EXPECT_LT((full - vec(c.expected["projection_on_lf"])).norm(), c.tol) << full.transpose();
  EXPECT_LT((heading - vec(c.expected["projection_on_heading_segment"])).norm(), c.tol)
      << heading.transpose();
  EXPECT_LT((segment - vec(c.expected["projection_on_segment_to_goal"])).norm(), c.tol)
      << segment.transpose();
  RecordProperty("lf_vertex_count", static_cast<int>(lf.polygon().size()));
}

TEST(LocalFreeSpace, StaysInsideSensedFreeSpaceWithBodyMargin) {
  // Every LF point keeps the body clear of every obstacle: centre-to-obstacle distance >= r.
  const GoldenCase c = goldenCase();
  const auto lf = LocalFreeSpace::fromScan(c.pose, c.scan, c.radius);
  for (const Vec2& v : lf.polygon()) EXPECT_GE(c.world.clearance(v), c.radius - 1e-9) << v.transpose();
}

TEST(LocalFreeSpace, RefinedMinimumFindsTheClosestPointOfADiskBetweenRays) {
  // A disk whose closest point lies between two rays: the refined bearing is much closer to
  // the true one than the ray spacing.
  KinematicWorld w;
  w.workspace = box(Vec2(-10, -10), Vec2(10, 10));
  const double bearing = 0.3 + 0.5 * (2.0 * 3.14159265358979323846 / 60);  // half-way between rays
  w.disks = {{Vec2(1.5 * std::cos(bearing), 1.5 * std::sin(bearing)), 0.5}};
  const Scan s = w.scan(Pose2{}, testing::fullTurnAngles(60), 3.0);
  const auto lf = LocalFreeSpace::fromScan(Pose2{}, s, 0.2);
  ASSERT_EQ(lf.obstaclePoints().size(), 1u);
  const Vec2 p = lf.obstaclePoints()[0];
  EXPECT_LT(std::abs(geometry::wrapAngle(std::atan2(p.y(), p.x()) - bearing)), 0.01);
  EXPECT_NEAR(p.norm(), 1.0, 0.01);
}

TEST(LocalFreeSpace, EmptyWhenBodyTouchesAnObstacle) {
  Scan s;
  s.angles = testing::fullTurnAngles(90);
  s.ranges.assign(90, 3.0);
  s.ranges[10] = 0.2;  // closer than the body radius
  EXPECT_TRUE(LocalFreeSpace::fromScan(Pose2{}, s, 0.25).empty());
  EXPECT_EQ(fullyActuatedLaw(LocalFreeSpace::fromScan(Pose2{}, s, 0.25), Vec2(5, 0), 1.0, 1.0),
            Vec2::Zero());
}

TEST(LocalFreeSpace, ContactToleranceReadsATouchingSurfaceAsContactNotAsEmpty) {
  // A wall touching the body ahead (range r on the rays around bearing 0): with a contact
  // tolerance LF keeps the centre on its boundary and lies behind the tangent line, so the
  // projections allow no motion towards the wall and every motion away from it.
  const double r = 0.25;
  Scan s;
  s.angles = testing::fullTurnAngles(360);
  s.ranges.assign(360, 3.0);
  for (std::size_t j = 0; j < s.angles.size(); ++j) {
    const double c = std::cos(s.angles[j]);
    if (c > 0.0) s.ranges[j] = std::min(3.0, r / c);  // the line x = r
  }
  s.ranges[180] = r - 0.005;  // a return slightly inside the body (within the tolerance)
  EXPECT_TRUE(LocalFreeSpace::fromScan(Pose2{}, s, r).empty());  // the strict rule
  LocalFreeSpaceOptions contact;
  contact.contact_tolerance = 0.01;
  const auto lf = LocalFreeSpace::fromScan(Pose2{}, s, r, contact);
  ASSERT_FALSE(lf.empty());
  for (const Vec2& q : lf.polygon()) EXPECT_LE(q.x(), 1e-9);  // nothing ahead of the tangent line
  EXPECT_NEAR(lf.projectOnRay(Vec2(1, 0), Vec2(2, 0)).x(), 0.0, 1e-9);  // no motion into the wall
  EXPECT_LT(lf.projectOnRay(Vec2(-1, 0), Vec2(-2, 0)).x(), -0.5);      // free motion away from it
  EXPECT_LT(lf.project(Vec2(-2, 0.5)).x(), -0.5);
  // Deeper than the tolerance is a penetration: empty.
  s.ranges[180] = r - 0.02;
  EXPECT_TRUE(LocalFreeSpace::fromScan(Pose2{}, s, r, contact).empty());
}

TEST(LocalFreeSpace, NanAndTinyRangesCountAsFreeAndNarrowFieldOfViewIsFilled) {
  Scan s;
  for (int i = 0; i < 31; ++i) s.angles.push_back(-0.5 + i / 30.0);  // 1 rad field of view
  s.ranges.assign(31, std::nan(""));
  s.ranges[3] = 0.0;
  const auto lf = LocalFreeSpace::fromScan(Pose2{}, s, 0.2);
  ASSERT_FALSE(lf.empty());
  // Behind the robot (outside the field of view) is free up to the box (rmax - r)/2.
  EXPECT_NEAR(lf.reach(Vec2(-1, 0)), 0.5 * (s.range_max - 0.2), 0.05);
  EXPECT_NEAR(lf.reach(Vec2(1, 0)), 0.5 * (s.range_max - 0.2), 0.05);
}

TEST(LocalFreeSpace, RejectsMalformedScansWithMessage) {
  Scan s;
  s.angles = {0.0, 0.1, 0.2};
  s.ranges = {1.0, 1.0};
  EXPECT_THROW(LocalFreeSpace::fromScan(Pose2{}, s, 0.1), std::invalid_argument);
  s.ranges = {1.0, 1.0, 1.0};
  s.angles = {0.0, 0.2, 0.1};
  try {
    LocalFreeSpace::fromScan(Pose2{}, s, 0.1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("increase"), std::string::npos) << e.what();
  }
}

TEST(FeedbackLaws, FullyActuatedClipsTheNormAndKeepsTheDirection) {
  const GoldenCase c = goldenCase();
  const auto lf = LocalFreeSpace::fromScan(c.pose, c.scan, c.radius);
  const Vec2 u = fullyActuatedLaw(lf, c.goal, 10.0, 0.3);
  const Vec2 raw = lf.project(c.goal) - c.pose.position;
  EXPECT_NEAR(u.norm(), 0.3, 1e-12);
  EXPECT_NEAR(u.normalized().dot(raw.normalized()), 1.0, 1e-12);
}

TEST(FeedbackLaws, UnicycleNeverReversesAndTurnsTowardsTheAngularGoal) {
  const GoldenCase c = goldenCase();
  const auto lf = LocalFreeSpace::fromScan(c.pose, c.scan, c.radius);
  // Goal up-left while heading +x: no forward speed (projection on heading is x itself), turn left.
  const auto g = unicycleGoals(lf, c.pose.psi, c.goal, AngularGoal::kProjectionOnLF);
  const auto cmd = unicycleLaw(c.pose.position, c.pose.psi, g, 0.4, 0.4);
  EXPECT_GE(cmd.v, 0.0);
  EXPECT_NEAR(cmd.v, 0.0, 1e-9);
  EXPECT_GT(cmd.omega, 0.0);
  const auto g2 = unicycleGoals(lf, 1.5, c.goal, AngularGoal::kMeanWithGoalSegment);
  EXPECT_GT(unicycleLaw(c.pose.position, 1.5, g2, 0.4, 0.4).v, 0.0);
}

// Driving straight at an obstacle's closest point puts the max-margin vertex of LF exactly on
// the heading ray (replan_hidden.yaml: heading pi/4 at a slab across the diagonal); the reach
// along the heading must still be the distance to that vertex, not 0 (which stopped the robot).
TEST(LocalFreeSpace, ReachAlongARayThroughAVertexIsNotZero) {
  const Polygon ws{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  const Polygon slab{{3.0, 3.0}, {3.4, 2.6}, {7.0, 6.2}, {6.6, 6.6}};  // across the diagonal
  KinematicWorld w{ws, {geometry::counterClockwise(slab)}, {}};
  std::vector<double> angles(101);
  for (int i = 0; i < 101; ++i) angles[i] = -M_PI + 2.0 * M_PI * (i + 0.5) / 101.0;  // a ray at 0
  const geometry::Pose2 pose{{5.0, 3.0}, 0.0};
  // Pick the heading towards the closest point of the slab's face (normal (1, -1) / sqrt 2).
  const Vec2 n = Vec2(-1.0, 1.0).normalized();
  geometry::Pose2 p = pose;
  p.psi = std::atan2(n.y(), n.x());
  const Scan scan = w.scan(p, angles, 3.0);
  LocalFreeSpaceOptions plain;
  plain.refine_minima = false;
  const auto lf = LocalFreeSpace::fromScan(p, scan, 0.25, plain);
  ASSERT_FALSE(lf.empty());
  const double range_ahead = scan.ranges[50];
  ASSERT_LT(range_ahead, 3.0);
  EXPECT_NEAR(lf.reach(n), 0.5 * (range_ahead - 0.25), 1e-6);
}

}  // namespace
}  // namespace rimp::reactive
