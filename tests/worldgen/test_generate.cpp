// The world generator: every family, normal and hard, loads, is solvable on the grid, is
// deterministic per seed and has the property its family is named for.
#include "rimp/worldgen/generate.hpp"

#include <gtest/gtest.h>
#include <Eigen/LU>

#include <cmath>
#include <set>

namespace {

using namespace rimp::worldgen;
using rimp::geometry::Vec2;
constexpr double kPi = 3.14159265358979323846;

struct Case {
  Family family;
  bool hard;
};

std::vector<Case> allCases() {
  std::vector<Case> cases;
  for (std::size_t f = 0; f < familyNames().size(); ++f)
    for (bool hard : {false, true}) cases.push_back({static_cast<Family>(f), hard});
  return cases;
}

class EveryFamily : public ::testing::TestWithParam<Case> {};

World make(Family f, std::uint64_t seed, bool hard, int objects = 0) {
  Options o;
  o.family = f;
  o.seed = seed;
  o.hard = hard;
  o.objects = objects;
  return generate(o);
}

double mahalanobis(const rimp::scenario::ObjectPrior& p, const Vec2& truth) {
  const Vec2 e = truth - p.mean;
  return std::sqrt(e.dot(p.covariance.inverse() * e));
}

Vec2 truthOf(const rimp::scenario::ScenarioWithTruth& s, int id) {
  for (const auto& [i, p] : s.truth.object_positions)
    if (i == id) return p;
  ADD_FAILURE() << "no truth for object " << id;
  return {};
}

TEST_P(EveryFamily, LoadsIsSolvableAndDeterministic) {
  const Case c = GetParam();
  std::set<std::string> texts;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(toString(c.family) + (c.hard ? " hard" : "") + " seed " + std::to_string(seed));
    const World w = make(c.family, seed, c.hard);
    // The text loads with no diagnostic, and the loader's reading is the returned scenario.
    EXPECT_TRUE(rimp::scenario::validateText(w.yaml, "generated.yaml").empty());
    const auto loaded = rimp::scenario::parseScenarioWithTruth(w.yaml, "generated.yaml");
    EXPECT_EQ(loaded.knowledge.objects.size(), w.scenario.knowledge.objects.size());
    // Solvable as written, in the order the header states.
    const auto sol = checkSolvable(loaded, w.steps, c.family != Family::Rotation);
    EXPECT_TRUE(sol.ok) << sol.why;
    EXPECT_EQ(sol.carry_lengths.size(), w.steps.size());
    // Same seed, same file; other seeds, other files.
    EXPECT_EQ(make(c.family, seed, c.hard).yaml, w.yaml);
    texts.insert(w.yaml);
    EXPECT_NE(w.yaml.find(c.family == Family::Patrol ? "# judge: patrol object=1 regions=r1,r2 cycles=2" : "# judge: task"),
              std::string::npos);
    const auto& k = w.scenario.knowledge;
    // Hard: 180 or 270 degree fields of view, the truth up to 3.5 sigma; normal: all round.
    if (c.hard) {
      EXPECT_TRUE(std::abs(k.sensor.fov - kPi) < 1e-5 || std::abs(k.sensor.fov - 1.5 * kPi) < 1e-5) << k.sensor.fov;
    } else {
      EXPECT_NEAR(k.sensor.fov, 2 * kPi, 1e-5);
    }
    for (const auto& step : w.steps) {
      const auto* prior = k.object(step.object);
      ASSERT_NE(prior, nullptr);
      EXPECT_LE(mahalanobis(*prior, truthOf(w.scenario, step.object)), (c.hard ? 3.5 : c.family == Family::Prior ? 3.0 : 2.0) + 0.02);
    }
    EXPECT_GE(k.sim.time_limit, c.family == Family::Patrol ? 200.0 : 300.0);
  }
  EXPECT_EQ(texts.size(), 3u);
}

INSTANTIATE_TEST_SUITE_P(Generator, EveryFamily, ::testing::ValuesIn(allCases()), [](const auto& info) {
  return toString(info.param.family) + (info.param.hard ? "_hard" : "");
});

// Every goal is occupied: each release target holds another object's truth.
TEST(Generator, RotationOccupiesEveryGoal) {
  for (int k = 2; k <= 4; ++k) {
    const World w = make(Family::Rotation, 3, k == 4, k);
    ASSERT_EQ(w.steps.size(), static_cast<std::size_t>(k));
    for (const auto& step : w.steps) {
      const Vec2 target = w.scenario.knowledge.region(step.region)->centroid();
      bool occupied = false;
      for (const auto& [id, p] : w.scenario.truth.object_positions)
        if (id != step.object && (p - target).norm() < 0.01) occupied = true;
      EXPECT_TRUE(occupied) << step.region;
    }
    // And without moving the occupants the task cannot be done: the check with the other
    // objects in place fails at some step.
    EXPECT_FALSE(checkSolvable(w.scenario, w.steps, true).ok);
  }
}

// Rooms: walls from boundary to boundary with one doorway, the region in another room than
// its object; hard doorways are 0.8-1.1 m wide.
TEST(Generator, RoomsHaveDoorwaysOfTheDrawnWidth) {
  for (bool hard : {false, true}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const World w = make(Family::Rooms, seed, hard);
      const auto& known = w.scenario.knowledge.workspace.known;
      ASSERT_GE(known.size(), 2u);
      ASSERT_EQ(known.size() % 2, 0u);
      for (std::size_t i = 0; i + 1 < known.size(); i += 2) {
        const double door = rimp::geometry::boundingBox(known[i + 1].vertices).first.y() -
                            rimp::geometry::boundingBox(known[i].vertices).second.y();
        EXPECT_GE(door, hard ? 0.8 - 1e-3 : 1.2 - 1e-3);
        EXPECT_LE(door, hard ? 1.1 + 1e-3 : 1.6 + 1e-3);
      }
    }
  }
}

// Hidden: the line of sight from the start to each object crosses an unknown obstacle.
TEST(Generator, HiddenObjectsAreBehindAnUnknownObstacle) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const World w = make(Family::Hidden, seed, seed % 2 == 0);
    const Vec2 start = w.scenario.knowledge.robot.initial_pose.position;
    for (const auto& step : w.steps) {
      const Vec2 o = truthOf(w.scenario, step.object);
      bool hidden = false;
      for (const auto& u : w.scenario.truth.unknown_obstacles)
        if (!u.is_disk && rimp::geometry::segmentPolygonDistance(start, o, u.polygon) == 0.0) hidden = true;
      EXPECT_TRUE(hidden) << "seed " << seed;
    }
  }
}

// Hard gaps: no two obstacles (and no obstacle and object) closer than 2r + 0.08 m, and some
// pair near it.
TEST(Generator, HardGapsAreTightButPassable) {
  double tightest = 1e9;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const World w = make(Family::Sequence, seed, true);
    const double r = w.scenario.knowledge.robot.radius;
    std::vector<rimp::geometry::Disk> disks;
    for (const auto& u : w.scenario.truth.unknown_obstacles)
      if (u.is_disk) disks.push_back(u.disk);
    for (const auto& [id, p] : w.scenario.truth.object_positions) disks.push_back({p, w.scenario.knowledge.object(id)->radius});
    for (std::size_t i = 0; i < disks.size(); ++i)
      for (std::size_t j = i + 1; j < disks.size(); ++j) {
        const double gap = (disks[i].center - disks[j].center).norm() - disks[i].radius - disks[j].radius;
        EXPECT_GE(gap, 2 * r + 0.08 - 2e-3);
        tightest = std::min(tightest, gap);
      }
  }
  EXPECT_LT(tightest, 2 * 0.25 + 0.25);
}

TEST(Generator, ClutterHasTwentyObjectsAndThirtyObstacles) {
  const World w = make(Family::Clutter, 2, false);
  EXPECT_EQ(w.scenario.knowledge.objects.size(), 20u);
  EXPECT_EQ(w.scenario.truth.unknown_obstacles.size(), 30u);
  EXPECT_EQ(w.steps.size(), 3u);
}

TEST(Generator, PriorErrorsSpanZeroToThreeSigma) {
  double lo = 1e9, hi = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const World w = make(Family::Prior, seed, false);
    for (const auto& step : w.steps) {
      const double m = mahalanobis(*w.scenario.knowledge.object(step.object), truthOf(w.scenario, step.object));
      lo = std::min(lo, m);
      hi = std::max(hi, m);
    }
  }
  EXPECT_LT(lo, 0.6);
  EXPECT_GT(hi, 2.4);
  EXPECT_LE(hi, 3.02);
}

// The grid check refuses a world whose region is walled off, and one whose gap is too narrow
// for the carried pair to pass.
TEST(Solvability, RefusesAWalledOffRegion) {
  World w = make(Family::Pick, 1, false);
  auto s = w.scenario;
  const auto c = s.knowledge.region("r1")->centroid();
  rimp::scenario::NamedPolygon ring;
  // A closed square box around the region (four walls as one non-convex polygon is not
  // allowed; four rectangles touching at the corners).
  const double a = 1.2, t = 0.1;
  auto rect = [](Vec2 lo, Vec2 hi) { return rimp::geometry::Polygon{lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}}; };
  s.knowledge.workspace.known.push_back({"w1", rect(c + Vec2(-a, -a), c + Vec2(a, -a + t)), false});
  s.knowledge.workspace.known.push_back({"w2", rect(c + Vec2(-a, a - t), c + Vec2(a, a)), false});
  s.knowledge.workspace.known.push_back({"w3", rect(c + Vec2(-a, -a), c + Vec2(-a + t, a)), false});
  s.knowledge.workspace.known.push_back({"w4", rect(c + Vec2(a - t, -a), c + Vec2(a, a)), false});
  const auto sol = checkSolvable(s, w.steps, true);
  EXPECT_FALSE(sol.ok);
  EXPECT_NE(sol.why.find("cannot be carried"), std::string::npos) << sol.why;
  EXPECT_TRUE(checkSolvable(w.scenario, w.steps, true).ok);
}

TEST(Generator, RefusesBadOptions) {
  Options o;
  o.family = Family::Pick;
  o.objects = 2;
  try {
    generate(o);
    FAIL() << "pick with 2 objects accepted";
  } catch (const GenerateError& e) {
    EXPECT_TRUE(e.badOptions());
  }
  o.family = Family::Rotation;
  o.objects = 1;
  EXPECT_THROW(generate(o), GenerateError);
  o.objects = 99;
  EXPECT_THROW(generate(o), GenerateError);
  EXPECT_FALSE(parseFamily("pik").has_value());
  EXPECT_EQ(parseFamily("swap"), Family::Rotation);
}

}  // namespace
