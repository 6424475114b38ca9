// ReactiveController::step (reactive.md §3) on single observations.
#include "kinematic_world.hpp"
#include "rimp/reactive/controller.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

namespace rimp::reactive {
namespace {

using testing::KinematicWorld;

const Polygon kWorkspace{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
const Polygon kL{{4, 2}, {7, 2}, {7, 3}, {5, 3}, {5, 6}, {4, 6}};

Observation observe(const KinematicWorld& w, const geometry::Pose2& pose, const Vec2& target, int rays = 360) {
  Observation o;
  o.pose = pose;
  o.target = target;
  o.scan = w.scan(pose, testing::fullTurnAngles(rays), 3.0);
  return o;
}

TEST(ReactiveController, StopsWithinTheGoalTolerance) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {}};
  const auto cmd = c.step(observe(w, {{2, 2}, 0.0}, Vec2(2.05, 2.0)));
  EXPECT_EQ(cmd.status, CommandStatus::kReached);
  EXPECT_EQ(cmd.v, 0.0);
  EXPECT_EQ(cmd.omega, 0.0);
}

TEST(ReactiveController, InOpenSpaceDrivesStraightAtTheTarget) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {}};
  const auto cmd = c.step(observe(w, {{2, 5}, 0.0}, Vec2(8, 5)));
  EXPECT_EQ(cmd.status, CommandStatus::kMoving);
  EXPECT_GT(cmd.v, 0.0);
  EXPECT_NEAR(cmd.omega, 0.0, 1e-9);
  EXPECT_LE(cmd.v, c.params().v_max);
}

TEST(ReactiveController, MasksRaysThatSeeFamiliarPolygonsOnly) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  c.setFamiliarPolygons({kL});
  KinematicWorld w{kWorkspace, {kL}, {{Vec2(2, 8), 0.4}}};
  const auto o = observe(w, {{3, 4}, 0.0}, Vec2(9, 9));
  const auto cmd = c.step(o);
  int hits_on_l = 0;
  for (std::size_t j = 0; j < o.scan.ranges.size(); ++j) {
    if (o.scan.ranges[j] >= 3.0) continue;
    const Vec2 p = o.pose.position + o.scan.ranges[j] * Vec2(std::cos(o.scan.angles[j]), std::sin(o.scan.angles[j]));
    if (geometry::distanceToBoundary(kL, p) < 1e-6) ++hits_on_l;
  }
  EXPECT_GT(hits_on_l, 0);
  EXPECT_EQ(cmd.masked_rays, hits_on_l);
}

TEST(ReactiveController, RebuildsOnlyWhenTheFamiliarPolygonsChange) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  EXPECT_TRUE(c.setFamiliarPolygons({kL}));
  const auto before = c.map(0.25);
  EXPECT_FALSE(c.setFamiliarPolygons({kL}));
  EXPECT_EQ(c.map(0.25), before);  // same object: nothing was rebuilt
  EXPECT_TRUE(c.setFamiliarPolygons({kL}, {0.3}));
  EXPECT_NE(c.map(0.25), before);
  ASSERT_NE(c.map(c.carriedBodyRadius(0.3)), nullptr);
  EXPECT_EQ(before->trees().size(), 1u);  // the old map stays valid for whoever holds it
}

TEST(ReactiveController, CarryingWithoutAMapForThatRadiusIsAClearError) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {}};
  auto o = observe(w, {{2, 5}, 0.0}, Vec2(8, 5));
  o.carried_radius = 0.3;
  try {
    c.step(o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos) << e.what();
  }
}

TEST(ReactiveController, BlockedWhenTheBodyTouchesAnUnknownObstacle) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {{Vec2(2.6, 5), 0.4}}};
  const auto cmd = c.step(observe(w, {{2, 5}, 0.0}, Vec2(8, 5)));
  EXPECT_EQ(cmd.status, CommandStatus::kBlocked);
  EXPECT_EQ(cmd.v, 0.0);
}

TEST(ReactiveController, ReverseLawBacksAwayFromAnObstacleTouchingTheFront) {
  // After a release the object touches the front of the body: the forward law has no room
  // ahead, the reverse law (the same law for the unicycle (x, psi + pi)) backs out towards a
  // target behind, and its clearance never decreases on the way.
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  KinematicWorld w{kWorkspace, {}, {{Vec2(2.6, 5), 0.35}}};  // touching: 2.6 - 0.35 - 0.25 = 0
  geometry::Pose2 pose{{2, 5}, 0.0};
  const Vec2 behind(1.5, 5.1);
  const auto forward = c.step(observe(w, pose, Vec2(4, 5)));
  EXPECT_EQ(forward.v, 0.0);
  Observation o = observe(w, pose, behind);
  o.drive = DriveMode::kReverse;
  double clearance = w.clearance(pose.position) - 0.25;
  const auto first = c.step(o);
  ASSERT_EQ(first.status, CommandStatus::kMoving);
  EXPECT_LT(first.v, 0.0);
  for (int k = 0; k < 200; ++k) {
    o = observe(w, pose, behind);
    o.drive = DriveMode::kReverse;
    const auto cmd = c.step(o);
    EXPECT_LE(cmd.v, 0.0);
    pose = testing::integrateUnicycle(pose, cmd.v, cmd.omega, 0.05);
    const double now = w.clearance(pose.position) - 0.25;
    EXPECT_GE(now, clearance - 1e-6) << "step " << k;
    clearance = std::max(clearance, now);
  }
  EXPECT_LT((pose.position - behind).norm(), 0.1);
  EXPECT_GT(w.clearance(pose.position) - 0.25, 0.4);
}

TEST(ReactiveController, TurnDriveTurnsInPlaceTowardsTheTargetWithinTheRateLimit) {
  ReactiveParams params;
  ReactiveController c(kWorkspace, 0.25, params);
  KinematicWorld w{kWorkspace, {}, {{Vec2(2.6, 5), 0.35}}};  // touching: turning is still allowed
  geometry::Pose2 pose{{2, 5}, 0.0};
  const Vec2 object(2.0, 6.0);  // to the left
  for (int k = 0; k < 400; ++k) {  // 20 s: the law's k_omega sets the rate
    Observation o = observe(w, pose, object);
    o.drive = DriveMode::kTurn;
    const auto cmd = c.step(o);
    EXPECT_EQ(cmd.v, 0.0);
    EXPECT_LE(std::abs(cmd.omega), params.omega_max);
    if (k == 0) {
      EXPECT_GT(cmd.omega, 0.0);
    }
    pose = testing::integrateUnicycle(pose, cmd.v, cmd.omega, 0.05);
  }
  EXPECT_EQ(pose.position, Vec2(2, 5));
  EXPECT_LT(std::abs(geometry::wrapAngle(pose.psi - 1.5707963267948966)), 0.02);
  // Carrying an object of radius 0.2 (centred 0.45 m ahead), the turn swings it round the
  // robot: towards the obstacle it touches (east) the safety filter scales the turn down before
  // the object disk reaches it (issue 10, problem 6; this drive used to be refused).
  const double rho = 0.2;
  auto object_clearance = [&](const geometry::Pose2& p) {
    return w.clearance(p.position + (0.25 + rho) * Vec2(std::cos(p.psi), std::sin(p.psi))) - rho;
  };
  const double psi0 = pose.psi;
  for (int k = 0; k < 200; ++k) {
    Observation o = observe(w, pose, Vec2(3.0, 5.0));
    o.drive = DriveMode::kTurn;
    o.carried_radius = rho;
    const auto cmd = c.step(o);
    EXPECT_EQ(cmd.v, 0.0);
    EXPECT_LE(cmd.omega, 0.0);
    for (int j = 1; j <= 10; ++j)
      EXPECT_GE(object_clearance(testing::integrateUnicycle(pose, 0.0, cmd.omega, 0.005 * j)), 0.0) << "step " << k;
    pose = testing::integrateUnicycle(pose, cmd.v, cmd.omega, 0.05);
  }
  EXPECT_LT(pose.psi, psi0 - 0.3) << "it turned towards the target as far as the object fits";
  EXPECT_LT(object_clearance(pose), 0.05);
}

// Issue 10 (generated rooms-hard worlds): a pillar 5 cm from a wall, the robot 0.2 m clear of
// both. The pillar's returns inside the wall's collar are mapped through h, and one landed 0.24 m
// from the model robot: the model-space local free space was empty and the law stopped for good
// although nothing touched the robot. Mapped returns never read closer than the physical
// clearance allows (floor_model_returns).
TEST(ReactiveController, AReturnMappedThroughACollarDoesNotStopABodyThatIsPhysicallyClear) {
  const Polygon south{{3.227, 0.0}, {3.427, 0.0}, {3.427, 6.404}, {3.227, 6.404}};
  const Polygon north{{3.227, 7.211}, {3.427, 7.211}, {3.427, 10.0}, {3.227, 10.0}};
  const Polygon south2{{6.391, 0.0}, {6.591, 0.0}, {6.591, 1.825}, {6.391, 1.825}};
  const Polygon north2{{6.391, 2.655}, {6.591, 2.655}, {6.591, 10.0}, {6.391, 10.0}};
  const std::vector<Polygon> walls{south, north, south2, north2};
  const Disk pillar{Vec2(2.596, 6.121), 0.577};
  KinematicWorld w{kWorkspace, walls, {pillar}};
  const geometry::Pose2 pose{{2.719, 5.097}, 1.93};
  ASSERT_GT(w.clearance(pose.position), 0.25 + 0.19);  // physically clear by almost 0.2 m
  // The rays of a 270 deg scanner of 101 rays, and the executor's rays cast over the unseen
  // quarter at the same spacing (SensedMap::completeScan).
  std::vector<double> angles;
  const double fov = 1.5 * M_PI, step = fov / 100.0;
  for (int k = 0; k <= 100; ++k) angles.push_back(-0.5 * fov + k * step);
  const int added = static_cast<int>(std::ceil((2.0 * M_PI - fov) / step)) - 1;
  for (int k = 1; k <= added; ++k) angles.push_back(0.5 * fov + k * (2.0 * M_PI - fov) / (added + 1));
  Observation o;
  o.pose = pose;
  o.target = Vec2(2.471, 5.088);
  o.scan = w.scan(pose, angles, 3.0);
  ReactiveParams floored;
  ReactiveParams unfloored;
  unfloored.floor_model_returns = false;
  ReactiveController with(kWorkspace, 0.25, floored), without(kWorkspace, 0.25, unfloored);
  with.setFamiliarPolygons(walls);
  without.setFamiliarPolygons(walls);
  // Poses around the pillar and the wall, physically clear by 5 cm or more: without the floor
  // some of them stop the law (the distortion this guards against), with it none does.
  int stopped_without = 0, stopped_with = 0;
  for (double px = 2.0; px <= 2.95; px += 0.05)
    for (double py = 4.8; py <= 5.6; py += 0.05) {
      if (w.clearance(Vec2(px, py)) < 0.25 + 0.05) continue;
      for (double psi = -3.0; psi < 3.2; psi += 0.5) {
        o.pose = {{px, py}, psi};
        o.scan = w.scan(o.pose, angles, 3.0);
        if (without.step(o).status == CommandStatus::kBlocked) ++stopped_without;
        if (with.step(o).status == CommandStatus::kBlocked) ++stopped_with;
      }
    }
  EXPECT_GT(stopped_without, 0);
  EXPECT_EQ(stopped_with, 0);
  // A body that really penetrates an unknown obstacle still stops.
  KinematicWorld touching{kWorkspace, walls, {{Vec2(2.5, 2.0), 0.3}}};
  EXPECT_EQ(with.step(observe(touching, {{2.5, 2.52}, 0.0}, Vec2(2.0, 4.0), 134)).status, CommandStatus::kBlocked);
}

// Issue 10 (generated rooms-hard): the carried object was pushed into a doorway jamb's corner that
// lay between two rays. The filter keeps both disks clear of the familiar polygons by their exact
// geometry, whatever the scan shows of them.
TEST(ReactiveControllerSafety, TheFilterKeepsTheCarriedObjectOffAFamiliarPolygonTheScanDoesNotShow) {
  const Polygon wall{{5.0, 0.0}, {5.2, 0.0}, {5.2, 5.0}, {5.0, 5.0}};
  const double rho = 0.28;
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  c.setFamiliarPolygons({wall}, {rho});
  Observation o;
  // The object's centre 1.5 cm beyond its radius from the wall's face, the robot behind it
  // facing the wall; the scan shows nothing of the wall at all.
  o.pose = {{5.2 + rho + 0.015 + 0.25 + rho, 4.0}, M_PI};
  o.carried_radius = rho;
  o.target = Vec2(2.0, 4.0);
  o.scan.angles = testing::fullTurnAngles(134);
  o.scan.ranges.assign(o.scan.angles.size(), 3.0);
  o.scan.range_max = 3.0;
  const double towards = c.safetyScale(o, 0.3, 0.0);
  EXPECT_LT(towards, 0.5);  // 0.1 s at 0.3 m/s would leave less than safety_margin
  EXPECT_EQ(c.safetyScale(o, -0.3, 0.0), 1.0);  // away from it: free
  ReactiveParams scan_only;
  scan_only.safety_familiar = false;
  ReactiveController blind(kWorkspace, 0.25, scan_only);
  blind.setFamiliarPolygons({wall}, {rho});
  EXPECT_EQ(blind.safetyScale(o, 0.3, 0.0), 1.0);  // the scan alone sees nothing in the way
}

// Issue 10 (the bar's pick-hard 41 under --guide none): turning in place with a carried
// object beside the corner of an unknown rock, a corner that lies between two rays (no return
// at it), the filter let each return's clearance grow while the object ran into the corner:
// 358 steps in contact. The corner the edges through the returns point to is kept clear too.
TEST(ReactiveController, SafetyFilterKeepsACarriedObjectOffAnUnknownCornerBetweenRays) {
  const Polygon rock = {{4.627, 4.717}, {5.061, 4.361}, {5.441, 4.525}, {5.458, 5.026}, {4.722, 5.055}};
  const KinematicWorld w{kWorkspace, {rock}, {}};
  const double rho = 0.189, r = 0.25;
  const Vec2 x(6.016, 5.047);
  // The heading at which the object's disk clears the rock by 2 mm, turned clockwise of the
  // corner: turning counter-clockwise swings the object into it.
  double psi = 2.70;
  while (psi < 3.2 && w.clearance(x + (r + rho) * Vec2(std::cos(psi), std::sin(psi))) - rho > 0.002) psi += 1e-5;
  ASSERT_LT(psi, 3.2);
  Observation o;
  o.pose = {x, psi};
  o.carried_radius = rho;
  o.target = Vec2(2.0, 4.0);
  o.scan = w.scan(o.pose, testing::fullTurnAngles(101), 3.0);
  const double omega = 1.0, horizon = ReactiveParams{}.safety_horizon;
  auto objectClearanceAfter = [&](double s) {
    const double turned = psi + s * omega * horizon;
    return w.clearance(x + (r + rho) * Vec2(std::cos(turned), std::sin(turned))) - rho;
  };
  ReactiveParams without;
  without.safety_corners = false;
  ReactiveController blind(kWorkspace, r, without);
  EXPECT_LT(objectClearanceAfter(blind.safetyScale(o, 0.0, omega)), 0.0)
      << "the control: the returns alone let the object into the corner";
  ReactiveController c(kWorkspace, r, ReactiveParams{});
  const double s = c.safetyScale(o, 0.0, omega);
  EXPECT_GE(objectClearanceAfter(s), 0.0) << "s = " << s;
  EXPECT_EQ(c.safetyScale(o, 0.0, -omega), 1.0) << "turning away from the corner stays free";
}

// The corners of a familiar wall are the familiar check's, by their exact geometry: corners
// reconstructed from its returns stood up to a ray spacing off its end in free space, and the
// carried pair, rounding the end of a room wall, stalled there (the bar's rooms-hard 44).
TEST(ReactiveController, SafetyFilterLeavesTheCornersOfFamiliarWallsToTheirGeometry) {
  const Polygon wall = {{2.838, 0.0}, {3.038, 0.0}, {3.038, 2.391}, {2.838, 2.391}};
  const KinematicWorld w{kWorkspace, {wall}, {}};
  Observation o;
  o.pose = {{2.20, 2.40}, 0.5};  // west of the wall, the object (0.28) beside its end
  o.carried_radius = 0.28;
  o.target = Vec2(6.0, 4.0);
  o.scan = w.scan(o.pose, testing::fullTurnAngles(101), 3.0);
  ReactiveParams without;
  without.safety_corners = false;
  ReactiveController blind(kWorkspace, 0.25, without), c(kWorkspace, 0.25, ReactiveParams{});
  blind.setFamiliarPolygons({wall}, {0.28});
  c.setFamiliarPolygons({wall}, {0.28});
  for (const double omega : {-1.0, -0.5, 0.0, 0.5, 1.0})
    for (const double v : {0.0, 0.2, 0.4})
      EXPECT_EQ(c.safetyScale(o, v, omega), blind.safetyScale(o, v, omega)) << "v " << v << " omega " << omega;
}

TEST(ReactiveController, InsideAFamiliarPolygonItStops) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  c.setFamiliarPolygons({kL});
  KinematicWorld w{kWorkspace, {}, {}};
  const auto cmd = c.step(observe(w, {{4.5, 4}, 0.0}, Vec2(8, 5)));
  EXPECT_EQ(cmd.status, CommandStatus::kInsideObstacle);
}

TEST(ReactiveController, TargetInsideAFamiliarPolygonIsReportedNotChased) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  c.setFamiliarPolygons({kL});
  KinematicWorld w{kWorkspace, {kL}, {}};
  const auto cmd = c.step(observe(w, {{2, 2}, 0.0}, Vec2(4.5, 4.0)));
  EXPECT_EQ(cmd.status, CommandStatus::kTargetInsideObstacle);
  EXPECT_EQ(cmd.v, 0.0);
}

TEST(ReactiveController, RejectsInvalidParameters) {
  ReactiveParams p;
  p.v_max = 0.0;
  EXPECT_THROW(ReactiveController(kWorkspace, 0.25, p), std::invalid_argument);
  ReactiveParams q;
  q.controller.p = 21.0;
  EXPECT_THROW(ReactiveController(kWorkspace, 0.25, q), std::invalid_argument);
}

TEST(RebaseReturns, AtTheScanPoseReproducesTheRanges) {
  KinematicWorld w{kWorkspace, {kL}, {{Vec2(2, 8), 0.4}}};
  const geometry::Pose2 pose{{3, 4}, 0.3};
  const auto angles = testing::fullTurnAngles(360);
  const Scan s = w.scan(pose, angles, 3.0);
  std::vector<Vec2> hits;
  std::vector<double> gaps;
  for (std::size_t j = 0; j < angles.size(); ++j) {
    hits.push_back(s.ranges[j] < 3.0 ? Vec2(pose.position + s.ranges[j] * Vec2(std::cos(pose.psi + angles[j]), std::sin(pose.psi + angles[j])))
                                     : Vec2(std::nan(""), std::nan("")));
    gaps.push_back(0.3);
  }
  const auto r = rebaseReturns(hits, gaps, pose.position, pose.psi, angles, 3.0, true);
  for (std::size_t j = 0; j < angles.size(); ++j) EXPECT_NEAR(r[j], s.ranges[j], 1e-9) << j;
}

TEST(RebaseReturns, FromAShiftedPoseMatchesAFreshScanOfAConvexObstacle) {
  KinematicWorld w{Polygon{{-50, -50}, {50, -50}, {50, 50}, {-50, 50}}, {}, {{Vec2(2, 0), 0.5}}};
  const auto angles = testing::fullTurnAngles(720);
  const Scan s = w.scan({{0, 0}, 0.0}, angles, 3.0);
  std::vector<Vec2> hits;
  for (std::size_t j = 0; j < angles.size(); ++j) {
    hits.push_back(s.ranges[j] < 3.0 ? Vec2(s.ranges[j] * Vec2(std::cos(angles[j]), std::sin(angles[j])))
                                     : Vec2(std::nan(""), std::nan("")));
  }
  const std::vector<double> gaps(angles.size(), 0.3);
  const geometry::Pose2 moved{{0.3, 0.1}, 0.2};
  const auto r = rebaseReturns(hits, gaps, moved.position, moved.psi, angles, 3.0, true);
  const Scan fresh = w.scan(moved, angles, 3.0);
  // Only the side seen from both poses is comparable; the closest return must agree.
  const double rmin = *std::min_element(r.begin(), r.end());
  const double fmin = *std::min_element(fresh.ranges.begin(), fresh.ranges.end());
  EXPECT_NEAR(rmin, fmin, 2e-3);
}

}  // namespace
}  // namespace rimp::reactive

namespace rimp::reactive {
namespace {

// The pull-back of §3.6 realises the model command: along a short unicycle step with the
// returned (v, ω), h(x) moves at v̂ e_φ and the model heading φ turns at ω̂ (this is where
// D²h enters). Checked at poses inside the L's collars, away from the limits.
TEST(ReactiveControllerPullBack, UnicycleCommandRealisesTheModelCommand) {
  ReactiveParams params;
  params.v_max = 10.0;  // keep the gain scaling out of the way
  params.omega_max = 10.0;
  ReactiveController c(kWorkspace, 0.25, params);
  c.setFamiliarPolygons({kL});
  const auto map = c.map(0.25);
  KinematicWorld w{kWorkspace, {kL}, {}};
  int checked = 0;
  for (const geometry::Pose2& pose : {geometry::Pose2{{3.3, 4.0}, 1.2}, geometry::Pose2{{5.6, 3.6}, 0.4},
                                      geometry::Pose2{{6.0, 1.5}, 0.1}, geometry::Pose2{{3.4, 2.0}, -0.5}}) {
    const auto cmd = c.step(observe(w, pose, Vec2(9, 9)));
    ASSERT_EQ(cmd.status, CommandStatus::kMoving) << pose.position.transpose();
    const auto ev = map->evaluate(pose.position, 1);
    ASSERT_GT((ev.h - pose.position).norm(), 1e-6) << "pose not inside a collar: " << pose.position.transpose();
    const double dt = 1e-6;
    const auto next = testing::integrateUnicycle(pose, cmd.v, cmd.omega, dt);
    const auto ev2 = map->evaluate(next.position, 1);
    const Vec2 a1 = ev.Dh * Vec2(std::cos(pose.psi), std::sin(pose.psi));
    const Vec2 a2 = ev2.Dh * Vec2(std::cos(next.psi), std::sin(next.psi));
    const double phi_rate = geometry::wrapAngle(std::atan2(a2.y(), a2.x()) - std::atan2(a1.y(), a1.x())) / dt;
    EXPECT_LT(((ev2.h - ev.h) / dt - cmd.model_velocity).norm(), 1e-4);
    EXPECT_NEAR(phi_rate, cmd.model_omega, 1e-4);
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

TEST(ReactiveControllerPullBack, CarryingCommandMovesTheCarriedCentreAlongTheModelField) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  const double rho = 0.2;
  c.setFamiliarPolygons({kL}, {rho});
  const auto map = c.map(c.carriedBodyRadius(rho));
  KinematicWorld w{kWorkspace, {kL}, {}};
  const geometry::Pose2 pose{{3.0, 4.0}, 0.3};
  auto o = observe(w, pose, Vec2(9, 9));
  o.carried_radius = rho;
  const auto cmd = c.step(o);
  ASSERT_EQ(cmd.status, CommandStatus::kMoving);
  const double dt = 1e-6;
  const auto next = testing::integrateUnicycle(pose, cmd.v, cmd.omega, dt);
  const Vec2 xc0 = pose.position + rho * Vec2(std::cos(pose.psi), std::sin(pose.psi));
  const Vec2 xc1 = next.position + rho * Vec2(std::cos(next.psi), std::sin(next.psi));
  EXPECT_GT((map->map(xc0) - xc0).norm(), 1e-6);  // inside a collar of the (r + ρ)-dilated L
  EXPECT_LT(((map->map(xc1) - map->map(xc0)) / dt - cmd.model_velocity).norm(), 1e-4);
  EXPECT_LE(std::abs(cmd.v), c.params().v_max + 1e-12);
  EXPECT_LE(std::abs(cmd.omega), c.params().omega_max + 1e-12);
}

// A control loop keeps stepping while another thread swaps the familiar set: every step sees
// one complete map (the old or the new), never a half-built one.
TEST(ReactiveControllerSwap, StepsWhileRebuildingInAnotherThread) {
  ReactiveController c(kWorkspace, 0.25, ReactiveParams{});
  const Polygon other{{6, 6}, {8, 6}, {8, 8}, {6, 8}};
  KinematicWorld w{kWorkspace, {kL, other}, {}};
  const auto o = observe(w, {{3.3, 4.0}, 1.2}, Vec2(9, 9), 101);
  std::atomic<bool> done{false};
  std::thread builder([&] {
    for (int k = 0; k < 40; ++k) c.setFamiliarPolygons(k % 2 ? std::vector<Polygon>{kL} : std::vector<Polygon>{kL, other});
    done = true;
  });
  int steps = 0;
  while (!done || steps < 10) {
    const auto cmd = c.step(o);
    EXPECT_EQ(cmd.status, CommandStatus::kMoving);
    ++steps;
  }
  builder.join();
  EXPECT_GT(steps, 0);
}

}  // namespace
}  // namespace rimp::reactive
