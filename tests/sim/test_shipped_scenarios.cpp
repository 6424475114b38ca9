// Every scenario shipped under deploy/scenarios builds a simulator and runs: the simulator
// accepts what the loader accepts, and the basic invariants hold on real geometry.
#include "rimp/scenario/scenario.hpp"
#include "rimp/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace rimp::sim {
namespace {

TEST(ShippedScenarios, EachBuildsASimulatorThatStepsWithoutPassingThroughObstacles) {
  const std::filesystem::path dir = RIMP_SCENARIO_DIR;
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(entry.path().filename().string());
    const auto scenario = scenario::loadScenarioWithTruth(entry.path().string());
    Simulator sim(scenario);
    EXPECT_EQ(sim.scan().ranges.size(), static_cast<std::size_t>(scenario.knowledge.sensor.rays));
    // Drive a wobbly path for 30 s; whatever it hits, the robot never ends inside an obstacle.
    for (int k = 0; k < 600; ++k) {
      sim.setCommand(0.4, 0.8 * std::sin(0.02 * k));
      sim.step();
      ASSERT_GE(sim.currentClearance().overall, -kContactTolerance) << "step " << k;
    }
    const Summary summary = sim.summary();
    EXPECT_EQ(summary.steps, 600u);
    EXPECT_GE(summary.min_clearance, -kContactTolerance);
    EXPECT_EQ(summary.fcl_fallbacks, 0u);
  }
  EXPECT_GE(count, 1);
}

}  // namespace
}  // namespace rimp::sim
