// Issue 10, failure classes seen on generated worlds (rooms, rooms-hard): the law's own stop is a
// stall only once it lasts, and the guide's look-ahead keeps the body's own clearance.
#include "context_parts.hpp"
#include "world.hpp"

#include "rimp/reactive/execution_context.hpp"
#include "rimp/reactive/guide.hpp"
#include "rimp/reactive/progress_checker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace {

using rimp::geometry::Pose2;
using rimp::geometry::Vec2;
using namespace rimp::reactive;

// Generated rooms-hard: a stop of the law (empty local free space) was taken at once for "no
// progress for 10 s", and the robot skipped four waypoints in four steps without moving.
TEST(LawStop, TheLawsOwnStopIsAStallOnlyOnceItLastsLawStopTime) {
  ExecutorParams params;
  params.law_stop_time = 1.0;
  rimp::test::ContextParts p(rimp::test::world(), params);
  StepInput in;
  in.pose = {{3.0, 3.0}, 0.0};
  // A return 0.2 m ahead of a 0.25 m body: the law's local free space is empty.
  in.scan = rimp::test::scanOf(in.pose, {{Vec2(3.2, 2.0), Vec2(3.2, 4.0)}});
  ProgressChecker progress = p.ctx.makeProgressChecker();
  progress.reset(0.0, Vec2(4.0, 3.0));
  StepOutput out;
  const Command c = p.ctx.lawStep(in, out, Vec2(4.0, 3.0), DriveMode::kForward);
  ASSERT_EQ(c.status, CommandStatus::kBlocked);
  for (double t = 0.0; t < 0.99; t += 0.05) {
    in.time = t;
    EXPECT_FALSE(p.ctx.drive(in, out, Vec2(4.0, 3.0), std::nullopt, 2.0, progress)) << "t = " << t;
    EXPECT_EQ(out.v, 0.0);
  }
  in.time = 1.0;
  EXPECT_TRUE(p.ctx.drive(in, out, Vec2(4.0, 3.0), std::nullopt, 2.0, progress));
  // A stop broken by a step of motion starts over.
  ProgressChecker again = p.ctx.makeProgressChecker();
  again.reset(0.0, Vec2(4.0, 3.0));
  EXPECT_FALSE(again.lawStopped(true, 0.0));
  EXPECT_FALSE(again.lawStopped(true, 0.9));
  EXPECT_FALSE(again.lawStopped(false, 0.95));
  EXPECT_FALSE(again.lawStopped(true, 1.0));
  EXPECT_FALSE(again.lawStopped(true, 1.9));
  EXPECT_TRUE(again.lawStopped(true, 2.0));
  // law_stop_time 0: at once (the rule before).
  ExecutorParams at_once;
  at_once.law_stop_time = 0.0;
  rimp::test::ContextParts q(rimp::test::world(), at_once);
  ProgressChecker now = q.ctx.makeProgressChecker();
  now.reset(0.0, Vec2(4.0, 3.0));
  in.time = 0.0;
  EXPECT_TRUE(q.ctx.drive(in, out, Vec2(4.0, 3.0), std::nullopt, 2.0, now));
}

// Generated rooms-hard 1028: past a doorway a pillar leaves the robot 6 cm on either side. The
// guide found only the narrow path (lethal clearance below the robot's radius), and its look-ahead
// chord with that clearance passed the pillar closer than the body fits: the law pressed the
// robot against it and stayed. The straight way to the look-ahead point keeps the law's radius.
TEST(GridGuide, TheLookAheadChordKeepsTheBodysOwnClearanceOnANarrowPath) {
  const Vec2 pillar(0.0, 0.0);
  const double pillar_radius = 0.4, law_radius = 0.25, narrow = 0.22;
  auto clearance = [&](const Vec2& p) { return (p - pillar).norm() - pillar_radius; };
  std::vector<Vec2> path{Vec2(-0.3, 0.6)};
  for (double deg : {110.0, 90.0, 70.0, 50.0, 30.0, 10.0})
    path.push_back(0.7 * Vec2(std::cos(deg * M_PI / 180.0), std::sin(deg * M_PI / 180.0)));
  auto search = [&](const Vec2&, const Vec2&, double radius, int, bool& found) {
    found = radius <= narrow + 1e-9;  // no path with room to turn, a narrow one
    return found ? path : std::vector<Vec2>{};
  };
  auto reach = [&](const Vec2& from, const Vec2& to, double radius, int) {
    const double need = std::min(radius, clearance(from)) - 1e-9;
    for (int k = 1; k <= 40; ++k)
      if (clearance(from + (to - from) * (k / 40.0)) < need) return false;
    return true;
  };
  GridGuide guide(search, nullptr, GridGuideParams{1.0, 5.0}, reach);
  GuideRequest q;
  q.body = path.front();
  q.goal = path.back();
  q.radius = 0.4;
  q.narrow_radius = narrow;
  q.law_radius = law_radius;
  const GuideAnswer a = guide.next(q);
  // The 70 deg point is in sight with the narrow clearance (0.23 m at the chord's closest), not
  // with the robot's own 0.25 m; the 90 deg point is.
  EXPECT_TRUE(reach(q.body, path[3], narrow, 0));
  EXPECT_FALSE(reach(q.body, path[3], law_radius, 0));
  EXPECT_NEAR((a.target - path[2]).norm(), 0.0, 1e-9) << rimp::geometry::toString(a.target);
  EXPECT_TRUE(reach(q.body, a.target, law_radius, 0));
}

}  // namespace
