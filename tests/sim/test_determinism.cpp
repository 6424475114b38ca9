#include "rimp/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "sim_fixtures.hpp"

namespace rimp::sim {
namespace {

scenario::ScenarioWithTruth noisyWorld() {
  auto s = test::room(10.0, 10.0, {2.0, 5.0}, 0.0);
  s.knowledge.sensor.scan_noise_std = 0.01;
  test::addObject(s, 1, 0.2, {4.0, 5.5});
  test::addObject(s, 2, 0.2, {3.0, 3.5});
  test::addUnknownDisk(s, "rock", {5.0, 7.0}, 0.4);
  test::addRecognizable(s, "shelf", test::square({7.0, 4.0}, 0.5));
  return s;
}

struct Recording {
  std::vector<std::vector<double>> scans;
  std::vector<std::vector<ObjectMeasurement>> measurements;
  nlohmann::json summary;
};

Recording record(std::uint64_t seed) {
  Simulator sim(noisyWorld(), seed);
  Recording out;
  for (int k = 0; k < 80; ++k) {
    out.scans.push_back(sim.scan().ranges);
    out.measurements.push_back(sim.cameraMeasurements());
    sim.setCommand(0.3, 0.4 * std::sin(0.1 * k));
    sim.step();
  }
  out.summary = sim.summaryJson();
  return out;
}

TEST(Determinism, SameSeedGivesIdenticalRuns) {
  const Recording a = record(42), b = record(42);
  ASSERT_EQ(a.scans, b.scans);
  ASSERT_EQ(a.measurements.size(), b.measurements.size());
  for (std::size_t k = 0; k < a.measurements.size(); ++k) {
    ASSERT_EQ(a.measurements[k].size(), b.measurements[k].size());
    for (std::size_t i = 0; i < a.measurements[k].size(); ++i) {
      EXPECT_EQ(a.measurements[k][i].object_id, b.measurements[k][i].object_id);
      EXPECT_EQ(a.measurements[k][i].y, b.measurements[k][i].y);
      EXPECT_EQ(a.measurements[k][i].covariance, b.measurements[k][i].covariance);
    }
  }
  EXPECT_EQ(a.summary, b.summary);
}

TEST(Determinism, DifferentSeedGivesDifferentNoiseButTheSameMotion) {
  const Recording a = record(42), b = record(43);
  EXPECT_NE(a.scans, b.scans);
  ASSERT_FALSE(a.measurements[0].empty());
  ASSERT_FALSE(b.measurements[0].empty());
  EXPECT_NE(a.measurements[0][0].y, b.measurements[0][0].y);
  // The robot's motion does not depend on the sensor noise.
  EXPECT_EQ(a.summary["final_pose"], b.summary["final_pose"]);
}

TEST(Determinism, SensorsAreStableWithinAStep) {
  Simulator sim(noisyWorld(), 7);
  sim.step();
  const auto scan1 = sim.scan().ranges;
  const auto camera1 = sim.cameraMeasurements();
  const auto scan2 = sim.scan().ranges;  // read again, in the other order
  const auto camera2 = sim.cameraMeasurements();
  EXPECT_EQ(scan1, scan2);
  ASSERT_EQ(camera1.size(), camera2.size());
  for (std::size_t i = 0; i < camera1.size(); ++i) EXPECT_EQ(camera1[i].y, camera2[i].y);
  sim.step();
  EXPECT_NE(sim.scan().ranges, scan1);  // the next step draws new noise
}

TEST(Determinism, SeedConstructorDefaultsToTheScenarioSeed) {
  auto s = noisyWorld();
  s.knowledge.sim.seed = 99;
  EXPECT_EQ(Simulator(s).scan().ranges, Simulator(s, 99).scan().ranges);
}

// rimp-sim --resume (issue 11): a simulator restored from a checkpoint goes on exactly as the one
// that wrote it: same sensors, same motion, same summary.
TEST(Checkpoint, ARestoredSimulatorGoesOnAsTheOriginal) {
  auto world = noisyWorld();
  Simulator a(world, 7);
  auto drive = [](Simulator& sim, int k) {
    sim.setCommand(0.3, 0.4 * std::sin(0.1 * k));
    sim.step();
  };
  for (int k = 0; k < 60; ++k) drive(a, k);
  const nlohmann::json saved = a.checkpoint();
  Simulator b(world, 7);
  b.restore(nlohmann::json::parse(saved.dump()));  // through text, as the file goes
  EXPECT_EQ(b.robotState().step, a.robotState().step);
  for (int k = 60; k < 120; ++k) {
    ASSERT_EQ(a.scan().ranges, b.scan().ranges) << "step " << k;
    ASSERT_EQ(a.cameraMeasurements().size(), b.cameraMeasurements().size()) << "step " << k;
    drive(a, k);
    drive(b, k);
    ASSERT_EQ(a.robotState().pose.position, b.robotState().pose.position) << "step " << k;
  }
  EXPECT_EQ(a.summaryJson(), b.summaryJson());
  EXPECT_EQ(a.checkpoint(), b.checkpoint());
}

// The summary's FCL fallback count is of the whole run: a resumed simulator adds its own to
// the count the checkpoint carries.
TEST(Checkpoint, TheFclFallbackCountGoesOnFromTheCheckpoint) {
  auto world = noisyWorld();
  Simulator a(world, 7);
  for (int k = 0; k < 10; ++k) {
    a.setCommand(0.3, 0.0);
    a.step();
  }
  nlohmann::json saved = a.checkpoint();
  ASSERT_TRUE(saved.at("summary").contains("fcl_fallbacks"));
  const auto before = a.summary().fcl_fallbacks;
  EXPECT_EQ(saved["summary"]["fcl_fallbacks"].get<std::size_t>(), before);
  saved["summary"]["fcl_fallbacks"] = before + 3;  // as a run with three fallbacks wrote it
  Simulator b(world, 7);
  b.restore(nlohmann::json::parse(saved.dump()));
  EXPECT_EQ(b.summary().fcl_fallbacks, before + 3);
  EXPECT_EQ(b.summaryJson()["fcl_fallbacks"].get<std::size_t>(), before + 3);
  EXPECT_EQ(b.checkpoint()["summary"]["fcl_fallbacks"].get<std::size_t>(), before + 3);
}

TEST(Checkpoint, ForeignOrMalformedCheckpointsAreRefusedAndChangeNothing) {
  auto world = noisyWorld();
  Simulator a(world, 7);
  for (int k = 0; k < 10; ++k) {
    a.setCommand(0.3, 0.0);
    a.step();
  }
  const nlohmann::json saved = a.checkpoint();
  Simulator other_seed(world, 8);
  EXPECT_THROW(other_seed.restore(saved), std::invalid_argument);
  EXPECT_EQ(other_seed.robotState().step, 0u);
  auto broken = saved;
  broken.erase("pose");
  EXPECT_THROW(other_seed.restore(broken), std::invalid_argument);
  broken = saved;
  broken["held"] = 9;
  Simulator c(world, 7);
  EXPECT_THROW(c.restore(broken), std::invalid_argument);
  EXPECT_EQ(c.robotState().step, 0u);
}

}  // namespace
}  // namespace rimp::sim
