// Per-step timing of rimp-reactive (issue 10, "Per-step timing"): the wall time of each control
// step, from the last sensor message of step k (RobotState, LaserScan, ObjectMeasurements,
// ObstacleDetections, whichever came last) to publishing cmd_vel k, and the planner's own times
// per request (PlanStatistics: setup_time, and the search as planning_time - setup_time). A step
// whose command is held in lockstep while a peer answers (a plan, a gripper result) is measured
// up to the hold: the wait is the peer's time, reported per request as the round trip. deploy/
// run.sh merges the file into summary.json ("control_step", "planner").
// A respawned rimp-reactive (deploy/run.sh --respawn) keeps what its earlier incarnations wrote
// to the file: one entry per incarnation with its own step times, and "control_step" and
// "planner" over all of them. The file is written now and then while running (a process killed
// with SIGKILL writes nothing at exit), atomically.
#pragma once

#include "rimp/dds/topics.hpp"

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace rimp::reactive_app {

class StepTiming {
 public:
  using Clock = std::chrono::steady_clock;
  /// A message of step k arrived now.
  void arrived(std::uint64_t step);
  /// Step k's command is published now (held: held back until a peer answers).
  void stepDone(std::uint64_t step, bool held);
  void requested(std::uint64_t request_id);
  void onPlan(const msg::WaypointBundle& bundle);
  /// Keeps the entries of the other incarnations that `path` holds (a respawn of the same run);
  /// this one is `incarnation`. Returns what was wrong with the file ("" when it was fine or absent).
  std::string keepEarlier(const std::string& path, std::uint64_t incarnation);
  /// {"control_step": {steps, held_steps, p50_ms, p99_ms, max_ms}, "planner": [per request],
  /// "incarnations": [{incarnation, control_step, planner, step_ms}]}: the first two over every
  /// incarnation kept and this one.
  std::string json() const;
  /// Written to path.tmp, then renamed: never half a file.
  bool write(const std::string& path) const;

 private:
  struct Plan {
    std::uint64_t request_id;
    int object_id;
    int outcome;
    double setup_s, search_s, planning_s, round_trip_s;
    std::uint64_t iterations;
  };
  std::map<std::uint64_t, Clock::time_point> last_arrival_;
  std::vector<double> step_ms_;
  std::uint64_t held_{0};
  std::map<std::uint64_t, Clock::time_point> requested_;
  std::vector<Plan> plans_;
  std::uint64_t incarnation_{0};
  struct Earlier {
    std::string incarnation;
    std::vector<double> step_ms;
    std::uint64_t held{0};
    std::vector<std::string> plans;  // each a JSON object, as written
  };
  std::vector<Earlier> earlier_;
};

/// The q-quantile (0..1) of `values` by the nearest-rank rule; 0 when empty.
double quantile(std::vector<double> values, double q);

}  // namespace rimp::reactive_app
