// Issue 10, problem 6: the drives the law was extended with (reverse, turn in place, and the
// carried pair in each) keep the forward law's guarantee, clear of every sensed obstacle; a grasp
// point is chosen only where the robot disk and the carried pair after the grip fit. Each
// closed-loop test steps the executor's law with a simulated scanner of a 180 deg field of view
// (the sector behind the robot is never seen) and integrates the unicycle exactly, as rimp-sim
// does; the obstacle was seen earlier, so it is one the executor knows.
#include "context_parts.hpp"
#include "world.hpp"

#include "rimp/reactive/behaviours/grasp.hpp"
#include "rimp/reactive/behaviours/recovery.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace {

using rimp::geometry::Disk;
using rimp::geometry::Pose2;
using rimp::geometry::Vec2;
using namespace rimp::reactive;

constexpr double kDt = 0.05;
constexpr double kR = 0.25;  // the test world's robot radius
const Disk kPillar{Vec2(1.3, 3.0), 0.3};

Vec2 heading(double psi) { return {std::cos(psi), std::sin(psi)}; }

// A scan of `rays` rays over the field of view `fov` (centred on the heading) that sees the disks
// and the test world's boundary and known wall (rimp-sim's rays pass through the held object, so
// it is not among the disks).
Scan scanOf(const Pose2& pose, const std::vector<Disk>& disks, double fov, int rays = 101) {
  const auto k = rimp::test::world();
  Scan s;
  s.range_max = 3.0;
  const bool full = fov >= 2.0 * M_PI - 1e-9;
  for (int i = 0; i < rays; ++i) {
    const double a = full ? -M_PI + 2.0 * M_PI * (i + 0.5) / rays : -0.5 * fov + fov * i / (rays - 1);
    const Vec2 d = heading(pose.psi + a);
    double range = s.range_max;
    if (const auto t = rimp::geometry::rayPolygonIntersection(pose.position, d, k.workspace.boundary))
      range = std::min(range, *t);
    for (const auto& w : k.workspace.known)
      if (const auto t = rimp::geometry::rayPolygonIntersection(pose.position, d, w.vertices)) range = std::min(range, *t);
    for (const auto& disk : disks)
      if (const auto t = rimp::geometry::rayDiskIntersection(pose.position, d, disk)) range = std::min(range, *t);
    s.angles.push_back(a);
    s.ranges.push_back(range);
  }
  return s;
}

Pose2 integrate(const Pose2& p, double v, double w, double dt) {
  if (std::abs(w * dt) < 1e-12) return {p.position + v * dt * heading(p.psi), p.psi};
  const double psi = p.psi + w * dt;
  return {p.position + (v / w) * Vec2(std::sin(psi) - std::sin(p.psi), std::cos(p.psi) - std::cos(psi)), psi};
}

// The smallest clearance to the pillar of the robot disk, and of the held object's disk (radius
// rho at x + (r + rho) e_psi), over the motion of one step (checked on 10 sub-steps).
double clearanceOverStep(const Pose2& from, double v, double w, double rho) {
  double c = std::numeric_limits<double>::infinity();
  for (int j = 0; j <= 10; ++j) {
    const Pose2 q = integrate(from, v, w, kDt * j / 10.0);
    c = std::min(c, (q.position - kPillar.center).norm() - kPillar.radius - kR);
    if (rho > 0.0) {
      const Vec2 o = q.position + (kR + rho) * heading(q.psi);
      c = std::min(c, (o - kPillar.center).norm() - kPillar.radius - rho);
    }
  }
  return c;
}

struct Parts : rimp::test::ContextParts {
  explicit Parts(ExecutorParams p = {}) : ContextParts(rimp::test::world(), std::move(p)) {}
  /// The robot saw the pillar on its way here (a full turn from `seen_from`).
  void sawPillarFrom(const Pose2& seen_from) {
    map.update(seen_from, scanOf(seen_from, {kPillar}, 2.0 * M_PI, 360), 0.0, tracker.beliefs());
  }
  StepInput input(const Pose2& pose, int held, double t) {
    tracker.update(pose, held, {});
    StepInput in;
    in.time = t;
    in.pose = pose;
    in.held_object = held;
    in.scan = scanOf(pose, {kPillar}, M_PI);
    map.update(pose, *in.scan, t, tracker.beliefs());
    return in;
  }
};

// The pillar lies 0.25 m behind the robot, outside a 180 deg field of view; the target of the
// drive lies beyond it.
TEST(SafeDrives, TheReverseDriveStopsShortOfAPillarBehindTheRobot) {
  Parts p;
  const Pose2 start{{2.1, 3.0}, 0.0};
  p.sawPillarFrom({{2.1, 3.0}, M_PI});
  Pose2 pose = start;
  double min_clearance = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 200; ++k) {
    const StepInput in = p.input(pose, 0, k * kDt);
    StepOutput out;
    p.ctx.lawStep(in, out, Vec2(0.4, 3.0), DriveMode::kReverse);
    EXPECT_LE(out.v, 0.0);
    min_clearance = std::min(min_clearance, clearanceOverStep(pose, out.v, out.omega, 0.0));
    pose = integrate(pose, out.v, out.omega, kDt);
  }
  EXPECT_GE(min_clearance, 0.0) << "the reverse drive backed into the pillar";
  // It did back up towards it (not a test that passes by standing still).
  EXPECT_LT((pose.position - kPillar.center).norm() - kPillar.radius - kR, 0.12);
}

// BackUp (recovery after a stall, the back-off after a release) uses the same drive.
TEST(SafeDrives, BackingUpAfterAStallKeepsClearOfWhatIsBehind) {
  Parts p;
  p.sawPillarFrom({{2.1, 3.0}, M_PI});
  Pose2 pose{{2.1, 3.0}, 0.0};
  BackUp b;
  b.start(p.ctx, p.input(pose, 0, 0.0), 1.0);  // 1 m back, through the pillar
  double min_clearance = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 200; ++k) {
    const StepInput in = p.input(pose, 0, k * kDt);
    StepOutput out;
    if (b.step(p.ctx, in, out) != BackUp::State::Running) break;
    min_clearance = std::min(min_clearance, clearanceOverStep(pose, out.v, out.omega, 0.0));
    pose = integrate(pose, out.v, out.omega, kDt);
  }
  EXPECT_GE(min_clearance, 0.0);
}

// BackUp while carrying (the recovery ladder's back offs): the reverse drive is the carrying
// law's, whose safety filter guards the object's disk too. With the bare robot's law the
// object swung into a pillar beside it (generated rooms seed 2011: 318 collision steps, the
// pair turning in place at a doorway). An obstacle behind on one side makes the reverse law
// turn; the pillar lies 4 cm beside the object, on either side.
TEST(SafeDrives, BackingUpWhileCarryingKeepsTheObjectClearOfAPillarBesideIt) {
  for (const double rear : {1.0, -1.0})
    for (const double side : {1.0, -1.0}) {
      Parts p;
      const double rho = p.k.objects[0].radius;
      const Pose2 start{{2.1, 3.0}, 0.0};
      const Vec2 object = start.position + (kR + rho) * heading(start.psi);
      // 4 cm from the object and 5 cm from the carrying law's disk at x_c (the law can move).
      const Disk beside{object + Vec2(0.15, side * 0.52), 0.3};
      const Disk behind{start.position + Vec2(-0.55, rear * 0.3), 0.15};
      auto scan = [&](const Pose2& q) { return scanOf(q, {beside, behind}, M_PI); };
      p.map.update(start, scanOf(start, {beside, behind}, 2.0 * M_PI, 360), 0.0, p.tracker.beliefs());
      Pose2 pose = start;
      BackUp b;
      p.tracker.update(pose, 1, {});
      StepInput in0;
      in0.pose = pose;
      in0.held_object = 1;
      b.start(p.ctx, in0, 0.5);
      double min_clearance = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 200; ++k) {
        p.tracker.update(pose, 1, {});
        StepInput in;
        in.time = k * kDt;
        in.pose = pose;
        in.held_object = 1;
        in.scan = scan(pose);
        p.map.update(pose, *in.scan, in.time, p.tracker.beliefs());
        StepOutput out;
        if (b.step(p.ctx, in, out) != BackUp::State::Running) break;
        for (int j = 0; j <= 10; ++j) {
          const Pose2 q = integrate(pose, out.v, out.omega, kDt * j / 10.0);
          const Vec2 o = q.position + (kR + rho) * heading(q.psi);
          min_clearance = std::min(min_clearance, (o - beside.center).norm() - beside.radius - rho);
          min_clearance = std::min(min_clearance, (q.position - behind.center).norm() - behind.radius - kR);
        }
        pose = integrate(pose, out.v, out.omega, kDt);
      }
      EXPECT_GE(min_clearance, 0.0) << "rear " << rear << ", side " << side
                                    << ": backing up swung the carried pair into an obstacle";
    }
}

// The carried pair with its target behind it: the carrying law moves x_c backwards (v < 0),
// towards the pillar the 180 deg sensor does not see (rotation-hard seed 11 of the bar: 400
// collision steps reversing into a pillar while carrying). Driven as kForward (the carry
// behaviour's drive) and as kReverse.
TEST(SafeDrives, TheCarriedPairReversingKeepsClearOfAPillarBehind) {
  for (const DriveMode mode : {DriveMode::kForward, DriveMode::kReverse}) {
    Parts p;
    p.sawPillarFrom({{2.1, 3.0}, M_PI});
    const double rho = p.k.objects[0].radius;
    Pose2 pose{{2.1, 3.0}, 0.0};
    double min_clearance = std::numeric_limits<double>::infinity();
    double moved_back = 0.0;
    for (int k = 0; k < 200; ++k) {
      const StepInput in = p.input(pose, 1, k * kDt);
      StepOutput out;
      p.ctx.lawStep(in, out, Vec2(0.6, 3.0), mode, rho);
      min_clearance = std::min(min_clearance, clearanceOverStep(pose, out.v, out.omega, rho));
      pose = integrate(pose, out.v, out.omega, kDt);
      moved_back = std::max(moved_back, 2.1 - pose.position.x());
    }
    EXPECT_GE(min_clearance, 0.0) << "mode " << static_cast<int>(mode) << ": the carried pair backed into the pillar";
    EXPECT_GT(moved_back, 0.1) << "mode " << static_cast<int>(mode) << ": it moved towards the target";
  }
}

// Turning the carried pair in place swings the object round the robot: towards a pillar beside
// the object the turn is scaled down before contact; away from it, it runs.
TEST(SafeDrives, TurningTheCarriedPairSwingsTheObjectClearOfAPillar) {
  Parts p;
  const double rho = p.k.objects[0].radius;
  // The robot at (2.1, 3.0) facing north; the object at (2.1, 3.45); the pillar south-west of
  // the robot, inside the circle the object sweeps, outside a 180 deg view facing north.
  const Pose2 start{{2.1, 3.0}, M_PI / 2};
  const Disk pillar = kPillar;
  ASSERT_LT((pillar.center - start.position).norm() - pillar.radius, kR + 2.0 * rho);
  p.sawPillarFrom({{2.1, 3.0}, -M_PI / 2});
  for (const double side : {1.0, -1.0}) {
    Pose2 pose = start;
    double min_clearance = std::numeric_limits<double>::infinity();
    double turned = 0.0;
    // Behind, a little to the west (side +1: the turn goes through the west, where the pillar is)
    // or to the east (side -1: through the open east).
    const Vec2 target = start.position + Vec2(-side * 0.01, -1.0);
    for (int k = 0; k < 200; ++k) {
      const StepInput in = p.input(pose, 1, k * kDt);
      StepOutput out;
      p.ctx.lawStep(in, out, target, DriveMode::kTurn, rho);
      EXPECT_EQ(out.v, 0.0);
      min_clearance = std::min(min_clearance, clearanceOverStep(pose, out.v, out.omega, rho));
      pose = integrate(pose, out.v, out.omega, kDt);
      turned = std::max(turned, std::abs(rimp::geometry::wrapAngle(pose.psi - start.psi)));
    }
    EXPECT_GE(min_clearance, 0.0) << "side " << side << ": the object swung into the pillar";
    EXPECT_GT(turned, 0.3) << "side " << side << ": the pair turned";
  }
}

// A grasp point beside a sensed pillar: the nearest point on the ring has the robot disk clear
// by grasp_clearance, but the carried pair after the grip (the carrying law's disk at x_c,
// wider sideways than the robot) would overlap the pillar. It is not chosen, and the point
// chosen has room for both.
TEST(SafeDrives, AGraspPointIsChosenOnlyWhereTheCarriedPairFits) {
  ExecutorParams params;
  params.object_return_margin = 0.05;  // a pillar 0.1 m from the object is stored as an obstacle
  params.free_object_margin = 0.05;
  Parts p(params);
  const Vec2 object = p.tracker.belief(1)->mean;  // (2, 7), radius 0.2
  const double rho = p.tracker.belief(1)->radius;
  const Disk pillar{Vec2(2.27, 6.82), 0.03};
  for (const Pose2& from : {Pose2{{3.5, 6.8}, M_PI}, Pose2{{2.0, 5.8}, M_PI / 2}, Pose2{{1.0, 6.6}, 0.0}})
    p.map.update(from, scanOf(from, {pillar}, 2.0 * M_PI, 1440), 0.0, p.tracker.beliefs());
  ASSERT_FALSE(p.map.freeForDisk(pillar.center, 0.05, 0, p.tracker.beliefs())) << "the pillar is in the map";
  const Vec2 robot(2.0, 5.0);
  const Vec2 nearest = object + (kR + rho + p.params.approach_margin) * Vec2(0.0, -1.0);
  ASSERT_TRUE(p.map.freeForDisk(nearest, kR + p.params.grasp_clearance, 1, p.tracker.beliefs()))
      << "the robot disk alone fits at the nearest point";
  const auto c = graspPoint(p.ctx, 1, object, robot);
  ASSERT_TRUE(c);
  const Vec2 xc = *c + rho * (object - *c).normalized();
  const double law = p.controller.carriedBodyRadius(rho);
  // (The map holds a point per 0.1 m cell of the pillar's surface, so its clearances are
  // measured to those points; to the disk itself they are at least positive.)
  EXPECT_GE((xc - pillar.center).norm() - pillar.radius - law, 0.0)
      << "grasp point " << rimp::geometry::toString(*c) << ": the carried pair would overlap the pillar";
  EXPECT_GE((*c - pillar.center).norm() - pillar.radius - kR, 0.0);
  EXPECT_TRUE(graspPoseFits(p.ctx, 1, object, *c, p.params.grasp_min_clearance));
  EXPECT_FALSE(graspPoseFits(p.ctx, 1, object, nearest, 0.0));
}

// The scan the law is given: a 180 deg scan is completed round the turn from what the map
// remembers; the sensor's own rays are kept as they are; a full turn is left alone.
TEST(SafeDrives, CompleteScanFillsTheUnseenSectorFromTheMap) {
  Parts p;
  p.sawPillarFrom({{2.1, 3.0}, M_PI});
  const Pose2 pose{{2.1, 3.0}, 0.0};
  const Scan real = scanOf(pose, {kPillar}, M_PI);
  const Scan full = p.map.completeScan(pose, real, p.tracker.beliefs());
  ASSERT_GT(full.angles.size(), real.angles.size());
  for (std::size_t k = 0; k < real.angles.size(); ++k) {
    EXPECT_EQ(full.angles[k], real.angles[k]);
    EXPECT_EQ(full.ranges[k], real.ranges[k]);
  }
  EXPECT_NO_THROW(validateScan(full));
  const double dtheta = M_PI / 100.0;
  EXPECT_GE(full.angles.back() - full.angles.front() + 1.5 * dtheta, 2.0 * M_PI) << "a full turn";
  // Straight behind: the pillar's near face, 0.5 m away, up to the map's cell and point width.
  double behind = std::numeric_limits<double>::infinity();
  for (std::size_t k = real.angles.size(); k < full.angles.size(); ++k)
    if (std::abs(rimp::geometry::wrapAngle(full.angles[k] - M_PI)) < dtheta) behind = full.ranges[k];
  EXPECT_NEAR(behind, 0.5, 0.1);
  const Scan turn = scanOf(pose, {kPillar}, 2.0 * M_PI);
  EXPECT_EQ(p.map.completeScan(pose, turn, p.tracker.beliefs()).angles.size(), turn.angles.size());
}

}  // namespace
