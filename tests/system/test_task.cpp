// The whole task in one process: the symbolic controller exactly as rimp-symbolic drives it
// (same geometric tie-break, onSuccess/onFailure on every outcome) on top of the simulator, the
// reactive action executor and the informative planner. The symbolic controller chooses the
// action order, so Fix mode and the executor's failure handling are exercised as deployed.
#include "task_runner.hpp"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <cstdlib>
#include <iostream>
#include <map>
#include <tuple>
#include <vector>

namespace {

namespace sym = rimp::symbolic;
using rimp::geometry::Vec2;
using rimp::test::runTask;
using rimp::test::TaskRun;

rimp::scenario::ScenarioWithTruth load(const std::string& name) {
  return rimp::scenario::loadScenarioWithTruth(RIMP_SOURCE_DIR "/deploy/scenarios/" + name + ".yaml");
}

// Every release predicate of the task names the object's final region: check the truth there.
void expectEveryObjectInItsTargetRegion(rimp::test::SystemHarness& h, const rimp::scenario::Knowledge& k,
                                        const std::map<int, std::string>& targets) {
  for (const auto& [object, region] : targets) {
    const Vec2 p = h.sim().objectTruePosition(object);
    EXPECT_TRUE(rimp::geometry::contains(k.region(region)->polygon, p))
        << "object " << object << " at " << p.transpose() << " is not in " << region;
  }
}

class LogLevelFromEnvironmentTask : public ::testing::Environment {
 public:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    if (const char* level = std::getenv("RIMP_LOG")) spdlog::set_level(spdlog::level::from_str(level));
  }
};
const auto* const kLogEnvironmentTask = ::testing::AddGlobalTestEnvironment(new LogLevelFromEnvironmentTask);

}  // namespace

// Sensor-noise seeds: the outcome must not hang on one draw.
class SymbolicTask : public ::testing::TestWithParam<std::uint64_t> {};
INSTANTIATE_TEST_SUITE_P(Seeds, SymbolicTask, ::testing::Values(1u, 2u, 3u),
                         [](const auto& info) { return "seed" + std::to_string(info.param); });

// Section VI-A with the symbolic controller choosing the order (its geometric tie-break picks
// GraspObject(3) first): every release target is occupied, so Fix mode has to run.
TEST_P(SymbolicTask, RotationIsAccomplishedWithFixModeNoCollisionAndEveryObjectInItsRegion) {
  const auto s = load("rotation");
  rimp::test::SystemHarness h(s, GetParam());
  const auto run = runTask(h, s.knowledge, 2400.0);
  EXPECT_EQ(run.end, sym::DecisionKind::Accomplished) << run.message;
  EXPECT_GE(run.fix_episodes, 1);
  EXPECT_EQ(h.sim().collisionCount(), 0u);
  EXPECT_EQ(h.sim().robotState().held_object, 0);
  expectEveryObjectInItsTargetRegion(h, s.knowledge, {{1, "r2"}, {2, "r3"}, {3, "r1"}});
}

TEST_P(SymbolicTask, SingleObjectIsAccomplishedWithoutCollisionAndTheObjectInR1) {
  const auto s = load("single_object");
  rimp::test::SystemHarness h(s, GetParam());
  const auto run = runTask(h, s.knowledge, 900.0);
  EXPECT_EQ(run.end, sym::DecisionKind::Accomplished) << run.message;
  EXPECT_EQ(h.sim().collisionCount(), 0u);
  expectEveryObjectInItsTargetRegion(h, s.knowledge, {{1, "r1"}});
}

// A Fix-mode sub-task that fails must leave what the symbolic controller expects: object i back
// in the gripper and the release reported Blocked, so its fallback (another ReleaseObject(i, .))
// can start. Here object 2's prior says it sits on r1's centroid (so it blocks ReleaseObject(1,
// r1)) with a covariance already below eps, but it truly lies out of sensor range in the far
// corner: the gripper refuses every grasp of it, DisassembleObject(2, x**) fails.
TEST(SymbolicTaskFixModeFailure, AFailedFixModeGraspsTheCarriedObjectAgainAndReportsTheReleaseBlocked) {
  const std::string path = ::testing::TempDir() + "/rimp_fix_failure.yaml";
  {
    std::ofstream f(path);
    f << R"(name: fix_failure
robot: {radius: 0.25, v_max: 0.4, omega_max: 1.0, initial_pose: [1.0, 1.0, 0.0]}
sensor: {range: 1.5, fov: 6.283185307179586, rays: 101, noise_fraction: 0.05, noise_floor: 0.01}
workspace:
  boundary: [[0.0, 0.0], [7.0, 0.0], [7.0, 7.0], [0.0, 7.0]]
regions:
  - name: r1
    polygon: [[4.5, 4.5], [5.5, 4.5], [5.5, 5.5], [4.5, 5.5]]
objects:
  - id: 1
    radius: 0.25
    prior: {mean: [2.0, 1.0], covariance: [[1.0e-4, 0.0], [0.0, 1.0e-4]]}
  - id: 2
    radius: 0.25
    prior: {mean: [5.0, 5.0], covariance: [[1.0e-4, 0.0], [0.0, 1.0e-4]]}
task: F(grasp_1 && F release_1_r1)
thresholds: {eps: 1.0e-3, eps_sigma: 1.0e-3, eps_mu: 0.3}
truth:
  objects:
    - {id: 1, position: [2.0, 1.0]}
    - {id: 2, position: [0.6, 6.4]}
)";
  }
  const auto s = rimp::scenario::loadScenarioWithTruth(path);
  rimp::test::SystemHarness h(s, 1);
  rimp::reactive::Action grasp;
  grasp.id = 1;
  grasp.kind = rimp::reactive::ActionKind::Grasp;
  grasp.object = 1;
  const auto g = h.run(grasp, 300.0);
  ASSERT_TRUE(g && g->succeeded) << (g ? g->message : "grasp did not end");
  rimp::reactive::Action release;
  release.id = 2;
  release.kind = rimp::reactive::ActionKind::Release;
  release.object = 1;
  release.region = "r1";
  release.target = s.knowledge.region("r1")->centroid();
  const auto o = h.run(release, 600.0);
  ASSERT_TRUE(o.has_value()) << "the release did not end; phase " << h.executor().status().phase;
  EXPECT_FALSE(o->succeeded);
  EXPECT_GE(h.executor().status().fix_episodes, 1);
  EXPECT_EQ(o->reason, rimp::reactive::FailureReason::Blocked) << o->message;
  EXPECT_EQ(h.sim().robotState().held_object, 1) << o->message;
  EXPECT_EQ(h.sim().collisionCount(), 0u);
}
