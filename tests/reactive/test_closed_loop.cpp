// Closed-loop behaviour of ReactiveController (reactive.md §3, §4) in a lockstep kinematic
// simulation: the reference run of closed_loop_reference.json and seeded random worlds.
#include "kinematic_world.hpp"
#include "random_worlds.hpp"
#include "rimp/reactive/controller.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>

namespace rimp::reactive {
namespace {

using testing::KinematicWorld;

Vec2 vec(const nlohmann::json& j) { return Vec2(j[0].get<double>(), j[1].get<double>()); }

struct RunResult {
  bool reached{false};
  double time{0.0};
  double min_clearance{std::numeric_limits<double>::infinity()};  ///< body surface to obstacles
  double min_det{std::numeric_limits<double>::infinity()};
  double path_length{0.0};
  double max_model_offset{0.0};  ///< max ‖h(x) - x‖ along the run: > 0 once inside a collar
  int steps{0};
};

// Unicycle at 1/dt Hz in lockstep with the controller; stops at the goal or the time limit.
RunResult run(const ReactiveController& controller, const KinematicWorld& world,
              geometry::Pose2 pose, const Vec2& goal, int rays, double range_max, double dt,
              double time_limit, std::optional<double> carried = std::nullopt,
              double fov = 2.0 * 3.14159265358979323846, bool scanner_sees_carried = true) {
  RunResult r;
  std::vector<double> angles = testing::fullTurnAngles(rays);
  if (fov < 2.0 * 3.14159265358979323846) {  // rays over [-fov/2, fov/2], centred on the heading
    for (int i = 0; i < rays; ++i) angles[i] = -0.5 * fov + fov * i / (rays - 1);
  }
  const double rad = controller.bodyRadius();
  for (double t = 0.0; t < time_limit; t += dt) {
    Observation o;
    o.pose = pose;
    o.target = goal;
    o.carried_radius = carried;
    KinematicWorld seen = world;
    if (carried && scanner_sees_carried) seen.disks.push_back({pose.position + (rad + *carried) * Vec2(std::cos(pose.psi), std::sin(pose.psi)), *carried});
    o.scan = seen.scan(pose, angles, range_max);
    const Command c = controller.step(o);
    if (c.status == CommandStatus::kReached) {
      r.reached = true;
      break;
    }
    r.min_det = std::min(r.min_det, c.det_Dh);
    if (!carried) r.max_model_offset = std::max(r.max_model_offset, (c.model_position - pose.position).norm());
    const auto next = testing::integrateUnicycle(pose, c.v, c.omega, dt);
    r.path_length += (next.position - pose.position).norm();
    pose = next;
    r.min_clearance = std::min(r.min_clearance, world.clearance(pose.position) - rad);
    if (carried) {
      const Vec2 obj = pose.position + (rad + *carried) * Vec2(std::cos(pose.psi), std::sin(pose.psi));
      r.min_clearance = std::min(r.min_clearance, world.clearance(obj) - *carried);
    }
    r.time = t + dt;
    ++r.steps;
  }
  return r;
}

struct Reference {
  KinematicWorld world;
  ReactiveParams params;
  double radius{0.0};
  geometry::Pose2 start;
  Vec2 goal;
  int rays{0};
  double range_max{0.0};
  double dt{0.05};
  Polygon familiar;
};

Reference loadReference() {
  std::ifstream in(std::string(RIMP_SHARED_DATA) + "/closed_loop_reference.json");
  if (!in) throw std::runtime_error("cannot open closed_loop_reference.json");
  const auto g = nlohmann::json::parse(in);
  Reference ref;
  // The file gives no workspace; the run lives in [0, 10]^2 (start, goal and obstacles do).
  ref.world.workspace = {Vec2(0, 0), Vec2(10, 0), Vec2(10, 10), Vec2(0, 10)};
  for (const auto& v : g["familiar_polygon_ccw"]) ref.familiar.push_back(vec(v));
  ref.world.polygons = {ref.familiar};
  ref.world.disks = {{vec(g["unknown_disk"]["center"]), g["unknown_disk"]["radius"].get<double>()}};
  const auto& robot = g["robot"];
  ref.radius = robot["radius"].get<double>();
  ref.start.position = Vec2(robot["start"][0].get<double>(), robot["start"][1].get<double>());
  ref.start.psi = robot["start"][2].get<double>();
  ref.params.controller.k_v = robot["k_v"].get<double>();
  ref.params.controller.k_omega = robot["k_omega"].get<double>();
  ref.params.v_max = robot["v_max"].get<double>();
  ref.params.omega_max = robot["omega_max"].get<double>();
  ref.dt = 1.0 / robot["control_rate_hz"].get<double>();
  const auto& d = g["diffeo"];
  ref.params.controller.epsilon = d["epsilon"].get<double>();
  ref.params.controller.varepsilon = d["varepsilon"].get<double>();
  ref.params.controller.mu1 = d["mu1"].get<double>();
  ref.params.controller.mu2 = d["mu2"].get<double>();
  ref.params.controller.p = d["p"].get<double>();
  ref.params.preprocess.join = DilationJoin::kMiter;  // "familiar_dilation": "miter by robot radius"
  ref.goal = vec(g["goal"]);
  ref.rays = g["scan"]["rays"].get<int>();
  ref.range_max = g["scan"]["range_max"].get<double>();
  return ref;
}

TEST(ClosedLoopReference, ReachesTheGoalWithPositiveClearanceAndPositiveDetDh) {
  const Reference ref = loadReference();
  ReactiveController controller(ref.world.workspace, ref.radius, ref.params);
  controller.setFamiliarPolygons({ref.familiar});
  const auto map = controller.map(ref.radius);
  ASSERT_EQ(map->trees().size(), 1u);
  EXPECT_EQ(map->trees()[0].pieces.size(), 2u);
  const RunResult r = run(controller, ref.world, ref.start, ref.goal, ref.rays, ref.range_max, ref.dt, 300.0);
  EXPECT_TRUE(r.reached) << "stopped after " << r.time << " s";
  EXPECT_GT(r.min_clearance, 0.0);
  EXPECT_GT(r.min_det, 0.0);
  EXPECT_GT(r.max_model_offset, 1e-3);  // the run did pass through the L's collars
  RecordProperty("time_s", std::to_string(r.time));
  RecordProperty("path_length_m", std::to_string(r.path_length));
  RecordProperty("min_clearance_m", std::to_string(r.min_clearance));
  std::cout << "reference run: reached=" << r.reached << " time=" << r.time << " s path=" << r.path_length
            << " m min_clearance=" << r.min_clearance << " m min_det=" << r.min_det
            << " max|h(x)-x|=" << r.max_model_offset << "\n";
}

TEST(ClosedLoopReference, NarrowFieldOfViewStillReachesTheGoalWithoutCollision) {
  const Reference ref = loadReference();
  ReactiveController controller(ref.world.workspace, ref.radius, ref.params);
  controller.setFamiliarPolygons({ref.familiar});
  const double fov = 4.0 * 3.14159265358979323846 / 3.0;  // 240 degrees
  const RunResult r = run(controller, ref.world, ref.start, ref.goal, ref.rays, ref.range_max, ref.dt,
                          300.0, std::nullopt, fov);
  EXPECT_TRUE(r.reached) << "stopped after " << r.time << " s";
  EXPECT_GT(r.min_clearance, 0.0);
  EXPECT_GT(r.min_det, 0.0);
  std::cout << "240-degree run: reached=" << r.reached << " time=" << r.time << " s min_clearance="
            << r.min_clearance << " m\n";
}

TEST(ClosedLoopReference, CarryingAnObjectReachesTheReleasePointWithoutCollision) {
  const Reference ref = loadReference();
  ReactiveController controller(ref.world.workspace, ref.radius, ref.params);
  const double rho = 0.2;
  controller.setFamiliarPolygons({ref.familiar}, {rho});
  const RunResult r = run(controller, ref.world, ref.start, Vec2(8.0, 8.5), 360, ref.range_max, ref.dt,
                          300.0, rho);
  EXPECT_TRUE(r.reached) << "stopped after " << r.time << " s";
  EXPECT_GT(r.min_clearance, 0.0);
  EXPECT_GT(r.min_det, 0.0);
  std::cout << "carrying run: reached=" << r.reached << " time=" << r.time << " s min_clearance="
            << r.min_clearance << " m\n";
}

struct WorldStats {
  int worlds{0}, reached{0}, collisions{0}, negative_det{0}, through_collars{0};
};

WorldStats runRandomWorlds(int count, std::uint64_t seed, int wall_polygons = 0) {
  WorldStats s;
  for (int i = 0; i < count; ++i) {
    std::mt19937_64 rng(seed + static_cast<std::uint64_t>(i));
    auto w = testing::randomFamiliarWorld(rng, 3, 12.0, wall_polygons);
    testing::addUnknownDisksStartAndGoal(rng, w, 2);
    KinematicWorld world;
    world.workspace = w.workspace;
    world.polygons = w.familiar;
    world.disks = w.unknown;
    ReactiveController controller(w.workspace, w.radius, ReactiveParams{});
    controller.setFamiliarPolygons(w.familiar);
    const RunResult r = run(controller, world, w.start, w.goal, 101, 3.0, 0.05, 300.0);
    ++s.worlds;
    s.reached += r.reached ? 1 : 0;
    s.collisions += r.min_clearance <= 0.0 ? 1 : 0;
    s.negative_det += r.min_det <= 0.0 ? 1 : 0;
    s.through_collars += r.max_model_offset > 1e-3 ? 1 : 0;
    if (!r.reached || r.min_clearance <= 0.0) {
      std::cout << "world seed " << seed + i << ": reached=" << r.reached << " time=" << r.time
                << " min_clearance=" << r.min_clearance << " start=" << w.start.position.transpose()
                << " goal=" << w.goal.transpose() << "\n";
    }
  }
  return s;
}

TEST(ClosedLoopRandomWorlds, NoCollisionAndAtLeast95PercentConvergence) {
  const WorldStats s = runRandomWorlds(20, 5000);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_EQ(s.negative_det, 0);
  EXPECT_GE(s.reached, static_cast<int>(std::ceil(0.95 * s.worlds))) << s.reached << "/" << s.worlds;
  EXPECT_GT(s.through_collars, s.worlds / 4);  // the worlds exercise h, not only open space
  std::cout << "random worlds: " << s.reached << "/" << s.worlds << " reached, " << s.collisions
            << " collisions, " << s.through_collars << " through collars\n";
}

TEST(ClosedLoopRandomWorlds, WithPolygonsPurgedIntoTheWallsNoCollisionAndAtLeast95PercentConvergence) {
  const WorldStats s = runRandomWorlds(10, 7000, 1);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_EQ(s.negative_det, 0);
  EXPECT_GE(s.reached, static_cast<int>(std::ceil(0.95 * s.worlds))) << s.reached << "/" << s.worlds;
  std::cout << "random wall worlds: " << s.reached << "/" << s.worlds << " reached, " << s.collisions
            << " collisions, " << s.through_collars << " through collars\n";
}

// 100 worlds: run by the "long" ctest label (RIMP_LONG_TESTS=1), skipped in the fast suite.
TEST(ClosedLoopRandomWorldsLong, HundredWorldsNoCollisionAndAtLeast95PercentConvergence) {
  if (!std::getenv("RIMP_LONG_TESTS")) GTEST_SKIP() << "set RIMP_LONG_TESTS=1 to run";
  const WorldStats s = runRandomWorlds(100, 9000);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_EQ(s.negative_det, 0);
  EXPECT_GE(s.reached, 95) << s.reached << "/" << s.worlds;
  std::cout << "random worlds (long): " << s.reached << "/" << s.worlds << " reached, " << s.collisions
            << " collisions, " << s.through_collars << " through collars\n";
}

TEST(ClosedLoopRandomWorldsLong, HundredWallWorldsNoCollisionAndAtLeast95PercentConvergence) {
  if (!std::getenv("RIMP_LONG_TESTS")) GTEST_SKIP() << "set RIMP_LONG_TESTS=1 to run";
  const WorldStats s = runRandomWorlds(100, 11000, 1);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_EQ(s.negative_det, 0);
  EXPECT_GE(s.reached, 95) << s.reached << "/" << s.worlds;
  std::cout << "random wall worlds (long): " << s.reached << "/" << s.worlds << " reached, "
            << s.collisions << " collisions, " << s.through_collars << " through collars\n";
}

}  // namespace
}  // namespace rimp::reactive

namespace rimp::reactive {
namespace {

// The geometry of deploy/scenarios/single_object.yaml between the known walls: an unknown disk
// (the pillar) sits inside the collar of 'wall_south' for the carried body, where h is not the
// identity, and leaves 0.93 m gaps on either side: too narrow for the enclosing disk of
// reactive.md §4 (1.0 m), wide enough for the robot-object capsule going lengthwise.
// Carrying past it from the north-west to r1 must keep positive clearance and arrive.
struct CollarWorld {
  KinematicWorld world;
  Polygon wall{{4.0, 0.0}, {4.4, 0.0}, {4.4, 4.0}, {4.0, 4.0}};
  Polygon wall_north{{6.0, 6.0}, {6.4, 6.0}, {6.4, 10.0}, {6.0, 10.0}};
  CollarWorld() {
    world.workspace = {Vec2(0, 0), Vec2(10, 0), Vec2(10, 10), Vec2(0, 10)};
    world.polygons = {wall, wall_north};
    world.disks = {{Vec2(5.2, 5.0), 0.35}};
  }
};

RunResult carryPastThePillar(const ReactiveParams& params) {
  CollarWorld w;
  ReactiveController controller(w.world.workspace, 0.25, params);
  controller.setFamiliarPolygons({w.wall, w.wall_north}, {0.25});
  // As in the simulator, the scanner sees through the carried object (it would otherwise hide
  // the pillar behind it).
  return run(controller, w.world, {{3.0, 6.5}, -0.3}, Vec2(8.5, 1.75), 101, 3.0, 0.05, 200.0, 0.25,
             2.0 * 3.14159265358979323846, false);
}

TEST(ClosedLoopCollar, CarryingPastAnUnknownDiskInsideACollarKeepsPositiveClearance) {
  const RunResult r = carryPastThePillar(ReactiveParams{});
  EXPECT_GT(r.min_clearance, 0.0);
  EXPECT_TRUE(r.reached) << "stopped after " << r.time << " s";
}

TEST(ClosedLoopCollar, SafetyFilterAloneKeepsPositiveClearance) {
  ReactiveParams p;
  p.map_unknown_returns = false;  // the returns rebased as if h were the identity
  const RunResult r = carryPastThePillar(p);
  EXPECT_GT(r.min_clearance, 0.0);
}

TEST(SafetyFilter, LeavesTheLawUnchangedInOpenSpace) {
  ReactiveController c(Polygon{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, 0.25, ReactiveParams{});
  KinematicWorld w{Polygon{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, {}, {}};
  Observation o;
  o.pose = {{2.0, 5.0}, 0.3};
  o.target = Vec2(8.0, 5.0);
  o.scan = w.scan(o.pose, testing::fullTurnAngles(101), 3.0);
  const Command cmd = c.step(o);
  EXPECT_EQ(cmd.status, CommandStatus::kMoving);
  EXPECT_DOUBLE_EQ(cmd.safety_scale, 1.0);
  EXPECT_GT(cmd.v, 0.0);
}

Observation observeAt(const KinematicWorld& w, const geometry::Pose2& pose, std::optional<double> carried) {
  Observation o;
  o.pose = pose;
  o.target = Vec2(9.0, 9.0);
  o.carried_radius = carried;
  o.scan = w.scan(pose, testing::fullTurnAngles(101), 3.0);
  return o;
}

TEST(SafetyFilter, ScalesAFullSpeedCommandIntoAWallSoTheBodyStaysClear) {
  const Polygon ws{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  ReactiveController c(ws, 0.25, ReactiveParams{});
  KinematicWorld w{ws, {Polygon{{2.3, 4.0}, {2.6, 4.0}, {2.6, 6.0}, {2.3, 6.0}}}, {}};
  const geometry::Pose2 pose{{2.0, 5.0}, 0.0};  // body surface 5 cm from the box
  const Observation o = observeAt(w, pose, std::nullopt);
  const double s = c.safetyScale(o, 0.4, 0.0);
  EXPECT_LT(s, 1.0);
  const auto next = testing::integrateUnicycle(pose, s * 0.4, 0.0, c.params().safety_horizon);
  EXPECT_GT(w.clearance(next.position) - 0.25, 0.0);
  EXPECT_DOUBLE_EQ(c.safetyScale(o, 0.0, 1.0), 1.0);  // turning in place sweeps nothing new
  EXPECT_DOUBLE_EQ(c.safetyScale(observeAt(w, {{2.0, 5.0}, 3.14159}, std::nullopt), 0.4, 0.0), 1.0);
}

TEST(SafetyFilter, ChecksTheCarriedBodyNotOnlyTheRobot) {
  const Polygon ws{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  ReactiveController c(ws, 0.25, ReactiveParams{});
  c.setFamiliarPolygons({}, {0.25});
  // The object (centre 0.5 m ahead, radius 0.25) is 5 cm from the box; the robot is 55 cm away.
  KinematicWorld w{ws, {Polygon{{2.8, 4.0}, {3.1, 4.0}, {3.1, 6.0}, {2.8, 6.0}}}, {}};
  const geometry::Pose2 pose{{2.0, 5.0}, 0.0};
  const Observation o = observeAt(w, pose, 0.25);
  const double s = c.safetyScale(o, 0.4, 0.0);
  EXPECT_LT(s, 1.0);
  const auto next = testing::integrateUnicycle(pose, s * 0.4, 0.0, c.params().safety_horizon);
  EXPECT_GT(w.clearance(next.position + 0.5 * Vec2(1, 0)) - 0.25, 0.0);
  Observation bare = o;
  bare.carried_radius.reset();
  EXPECT_DOUBLE_EQ(c.safetyScale(bare, 0.4, 0.0), 1.0);  // the robot alone has room
}

}  // namespace
}  // namespace rimp::reactive
