// Benchmark of the reactive controller (reactive.md §3): control-step time (median, p99) versus
// the number of familiar polygons and scan rays, and DiffeoMap rebuild time.
// Targets: <= 0.3 ms median per step with 10 polygons and 360 rays; <= 20 ms per rebuild.
// Usage: bench_reactive [seed]. Times are the minimum of 3 repeats of each step.
#include "kinematic_world.hpp"
#include "random_worlds.hpp"
#include "rimp/reactive/controller.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace rimp::reactive;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[k];
}

// The machine is shared: each step is timed 3 times and the minimum kept, so a preemption
// does not show up as a slow step (the step is deterministic).
double timeStep(const ReactiveController& controller, const Observation& o, Command& out) {
  double best = 1e300;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = Clock::now();
    out = controller.step(o);
    best = std::min(best, ms(Clock::now() - t0));
  }
  return best;
}

double worldSize(int polygons) { return polygons <= 5 ? 10.0 : polygons <= 10 ? 14.0 : 20.0; }

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  std::printf("# bench_reactive seed=%llu\n", static_cast<unsigned long long>(seed));
  std::printf("%-9s %-5s %-7s %12s %12s %12s %10s\n", "polygons", "rays", "steps", "median_ms",
              "p99_ms", "collar_med", "in_collar");
  std::vector<std::pair<int, double>> rebuilds;
  for (int polygons : {1, 5, 10, 20}) {
    std::mt19937_64 rng(seed * 1000 + polygons);
    auto w = testing::randomFamiliarWorld(rng, polygons, worldSize(polygons));
    testing::addUnknownDisksStartAndGoal(rng, w, 2);
    testing::KinematicWorld world{w.workspace, w.familiar, w.unknown};
    ReactiveController controller(w.workspace, w.radius, ReactiveParams{});
    // Rebuild time: median of 10 builds of the same set.
    std::vector<double> build_ms;
    for (int k = 0; k < 10; ++k) {
      const auto t0 = Clock::now();
      auto m = DiffeoMap::build(w.workspace, w.familiar, w.radius, controller.params().diffeo());
      build_ms.push_back(ms(Clock::now() - t0));
    }
    rebuilds.emplace_back(polygons, percentile(build_ms, 0.5));
    controller.setFamiliarPolygons(w.familiar);
    for (int rays : {101, 360, 1080}) {
      const auto angles = testing::fullTurnAngles(rays);
      std::vector<double> all, collar;
      // Closed-loop steps along a run to the goal, then steps at random free poses.
      auto pose = w.start;
      for (int k = 0; k < 3000; ++k) {
        Observation o;
        o.pose = pose;
        o.target = w.goal;
        o.scan = world.scan(pose, angles, 3.0);
        Command c;
        const double dt = timeStep(controller, o, c);
        if (c.status == CommandStatus::kReached) break;
        all.push_back(dt);
        if ((c.model_position - pose.position).norm() > 1e-12) collar.push_back(dt);
        pose = testing::integrateUnicycle(pose, c.v, c.omega, 0.05);
      }
      std::uniform_real_distribution<double> u(0.0, w.size), ua(-3.14159, 3.14159);
      const auto map = controller.map(w.radius);
      for (int k = 0; k < 1000;) {
        const rimp::geometry::Pose2 p{Vec2(u(rng), u(rng)), ua(rng)};
        if (world.clearance(p.position) < w.radius + 0.02 || map->insideObstacle(p.position)) continue;
        Observation o;
        o.pose = p;
        o.target = w.goal;
        o.scan = world.scan(p, angles, 3.0);
        Command c;
        const double dt = timeStep(controller, o, c);
        all.push_back(dt);
        if ((c.model_position - p.position).norm() > 1e-12) collar.push_back(dt);
        ++k;
      }
      std::printf("%-9d %-5d %-7zu %12.4f %12.4f %12.4f %9.0f%%\n", polygons, rays, all.size(),
                  percentile(all, 0.5), percentile(all, 0.99), percentile(collar, 0.5),
                  100.0 * collar.size() / all.size());
    }
  }
  std::printf("\n%-9s %14s\n", "polygons", "rebuild_med_ms");
  for (const auto& [n, t] : rebuilds) std::printf("%-9d %14.3f\n", n, t);
  return 0;
}
