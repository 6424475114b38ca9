// Wall time of one simulator cycle (sensors + step) on the shipped scenarios.
#include "rimp/scenario/scenario.hpp"
#include "rimp/sim/simulator.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

int main() {
  for (const auto& entry : std::filesystem::directory_iterator(RIMP_SCENARIO_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    rimp::sim::Simulator sim(rimp::scenario::loadScenarioWithTruth(entry.path().string()));
    const int steps = 2000;
    std::size_t sink = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < steps; ++k) {
      sink += sim.scan().ranges.size() + sim.cameraMeasurements().size() + sim.newlyRecognized().size();
      sim.setCommand(0.4, 0.8 * std::sin(0.02 * k));
      sim.step();
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-28s %8.1f us/cycle  collisions %llu  (%zu)\n", entry.path().filename().c_str(),
                us / steps, static_cast<unsigned long long>(sim.summary().collisions), sink);
  }
}
