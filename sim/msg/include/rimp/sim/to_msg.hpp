// The simulator's readings as messages of the contract: the one place where rimp-sim's sensor
// messages are assembled (rimp-sim publishes them; tests/dds/fuzz_seeds writes its corpora from
// them), so the two cannot drift apart. The DDS edge of the sim library: the library itself
// stays free of DDS types.
#pragma once

#include "rimp/dds/topics.hpp"
#include "rimp/sim/simulator.hpp"

#include <cstdint>

namespace rimp::sim {

/// What the messages carry beyond the simulator's state: the clock mode and the world id
/// (SimClock.world, kept across --resume).
struct BundleContext {
  msg::ClockMode mode{msg::CLOCK_MODE_LOCKSTEP};
  std::uint64_t world{0};
};

msg::SimClock clockMsg(const Simulator& sim, const BundleContext& context);
msg::RobotState stateMsg(const Simulator& sim);
msg::LaserScan scanMsg(const Simulator& sim);
msg::ObjectMeasurements objectsMsg(const Simulator& sim);
msg::ObstacleDetections obstaclesMsg(const Simulator& sim);

/// Step k's clock, state and sensors in one SensorBundle (headers are the writer's:
/// rimp::dds::Writer::publish stamps the bundle and copies its header into the parts).
msg::SensorBundle bundleMsg(const Simulator& sim, const BundleContext& context);

}  // namespace rimp::sim
