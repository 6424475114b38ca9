// Fix mode and what the task already did (issue 10, problem 3): in a cyclic swap the carried body
// passes the goals filled before, and a stall next to one of them used to make Fix mode carry
// that object off to x** and leave it there. Simulator + executor in lockstep on a small world
// written here (not a shipped scenario): object 2 is released in r1 by the task, object 1 is
// grasped next to it and its release towards r2 stalls (held still for longer than stall_time).
#include "harness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace {

using rimp::geometry::Vec2;
using rimp::reactive::Action;
using rimp::reactive::ActionKind;

// Object 1 starts 0.3 m (gap) from r1's centre, where the task will put object 2; object 3 is
// given at `third` (0.45 m gap from object 1 when next to it, or far away).
std::string world(const std::string& third) {
  return R"(
robot: {radius: 0.25, v_max: 0.4, omega_max: 1.0, initial_pose: [4.6, 2.0, 3.14159]}
sensor: {range: 3.0, rays: 101}
workspace:
  boundary: [[0, 0], [8, 0], [8, 8], [0, 8]]
regions:
  - {name: r1, polygon: [[1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5]]}
  - {name: r2, polygon: [[6, 6], [7, 6], [7, 7], [6, 7]]}
objects:
  - {id: 1, radius: 0.2, prior: {mean: [2.0, 2.7], covariance: [[1e-6, 0], [0, 1e-6]]}}
  - {id: 2, radius: 0.2, prior: {mean: [3.8, 2.0], covariance: [[1e-6, 0], [0, 1e-6]]}}
  - {id: 3, radius: 0.2, prior: {mean: )" + third + R"(, covariance: [[1e-6, 0], [0, 1e-6]]}}
task: F(grasp_2 && F release_2_r1) && F(grasp_1 && F release_1_r2)
truth:
  objects: [{id: 1, position: [2.0, 2.7]}, {id: 2, position: [3.8, 2.0]}, {id: 3, position: )" + third + R"(}]
)";
}

struct Episode {
  bool ok{false};
  std::string why;
  std::vector<int> grasped;  // every object the gripper took, in order
  Vec2 home{0.0, 0.0};       // where the task released object 2
  rimp::scenario::ScenarioWithTruth s;
  std::uint64_t collisions{0};
  Vec2 truth1, truth2, truth3;
  std::string task_region2;
  Vec2 belief2{0.0, 0.0};
};

Action action(std::uint64_t id, ActionKind kind, int object, const rimp::scenario::Knowledge& k,
              const std::string& region = "") {
  Action a;
  a.id = id;
  a.kind = kind;
  a.object = object;
  a.region = region;
  if (!region.empty()) a.target = k.region(region)->centroid();
  return a;
}

// Grasp 2, release it in r1, grasp 1, release it in r2 with the first stall_time + 1 s held still.
Episode runEpisode(const std::string& third) {
  Episode r;
  r.s = rimp::scenario::parseScenarioWithTruth(world(third), "fix_mode.yaml");
  auto params = rimp::reactive::ExecutorParams::fromScenario(r.s.knowledge);
  params.informative = false;  // the objects are localized: no plans needed, and fast
  rimp::test::SystemHarness h(r.s, 1, params);
  const auto& k = r.s.knowledge;
  auto step = [&](const Action& a, double max_time, double hold = 0.0) -> bool {
    h.executor().startAction(a);
    const double t0 = h.sim().robotState().time;
    while (h.sim().robotState().time < t0 + max_time) {
      h.holdStill(h.sim().robotState().time < t0 + hold);
      const int before = h.sim().robotState().held_object;
      const auto out = h.stepOnce();
      const int after = h.sim().robotState().held_object;
      if (after != 0 && after != before) r.grasped.push_back(after);
      if (out.outcome && out.outcome->action_id == a.id) {
        r.why = out.outcome->message;
        return out.outcome->succeeded;
      }
    }
    r.why = "action " + std::to_string(a.id) + " did not end";
    return false;
  };
  r.ok = step(action(1, ActionKind::Grasp, 2, k), 120.0) && step(action(2, ActionKind::Release, 2, k, "r1"), 120.0);
  if (r.ok) r.home = h.sim().objectTruePosition(2);
  r.ok = r.ok && step(action(3, ActionKind::Grasp, 1, k), 120.0) &&
         step(action(4, ActionKind::Release, 1, k, "r2"), 600.0, k.controller.stall_time + 1.0);
  r.collisions = h.sim().collisionCount();
  r.truth1 = h.sim().objectTruePosition(1);
  r.truth2 = h.sim().objectTruePosition(2);
  r.truth3 = h.sim().objectTruePosition(3);
  if (const auto* b = h.executor().belief(2)) {
    r.task_region2 = b->task_region;
    r.belief2 = b->mean;
  }
  return r;
}

bool inside(const rimp::scenario::ScenarioWithTruth& s, const std::string& region, const Vec2& p) {
  return rimp::geometry::signedDistance(s.knowledge.region(region)->polygon, p) <= 0.0;
}

TEST(FixMode, AStallNextToAnObjectTheTaskPlacedMovesAnotherBlockerInstead) {
  // Object 3 is a little farther from the stalled carried body than object 2, which the task put
  // in r1: Fix mode must take 3 (before: the nearest, 2, carried out of r1).
  const Episode r = runEpisode("[2.0, 3.55]");
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(r.collisions, 0u);
  ASSERT_GE(r.grasped.size(), 3u);
  EXPECT_EQ(r.grasped[2], 3) << "Fix mode's first grasp is the blocker's";
  EXPECT_EQ(std::count(r.grasped.begin(), r.grasped.end(), 2), 1) << "object 2 was grasped again";
  EXPECT_LT((r.truth2 - r.home).norm(), 1e-6) << "object 2 left where the task released it";
  EXPECT_TRUE(inside(r.s, "r1", r.truth2));
  EXPECT_TRUE(inside(r.s, "r2", r.truth1));
}

TEST(FixMode, AnObjectTheTaskPlacedThatMustMoveIsPutBack) {
  // Nothing else near the stalled carried body: object 2 has to move, and goes back to r1 once
  // object 1 is released (before: left at x**, outside r1).
  const Episode r = runEpisode("[6.5, 2.0]");
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_EQ(r.collisions, 0u);
  ASSERT_GE(r.grasped.size(), 3u);
  EXPECT_EQ(r.grasped[2], 2) << "Fix mode had to take object 2";
  EXPECT_TRUE(inside(r.s, "r2", r.truth1));
  EXPECT_TRUE(inside(r.s, "r1", r.truth2)) << "object 2 ends at " << rimp::geometry::toString(r.truth2)
                                           << ", outside r1 where the task released it";
  EXPECT_LT((r.belief2 - r.truth2).norm(), 0.05) << "the belief remembers where it was put back (Remark 1)";
  EXPECT_EQ(r.task_region2, "r1") << "the placement record still says r1";
}

}  // namespace
