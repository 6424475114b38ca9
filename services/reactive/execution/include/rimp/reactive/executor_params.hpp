// The action executor's parameters: the scenario's `executor:` section (every tuning constant,
// with unit and default: rimp/scenario/executor_settings.hpp) plus the command-line baselines.
#pragma once

#include "rimp/scenario/executor_settings.hpp"
#include "rimp/scenario/scenario.hpp"

#include <string>

namespace rimp::reactive {

struct ExecutorParams : scenario::ExecutorSettings {
  /// Baselines (rimp batch --no-replan / --no-informative) that show what the architecture buys.
  /// replan = false: the replanning conditions (i)-(iii), the stall replan and the replan at x*
  /// are logged but never ask for a new plan; an object still not localized at x* fails the
  /// action (cannot localize), since grasping it is unsafe (paper §II-B).
  bool replan{true};
  /// informative = false: no informative plan; GraspObject drives to a grasp point around the
  /// object's mean as it was when the action started (the prior mean), faces that mean and
  /// grips there whatever its uncertainty; the simulator decides whether the object is there.
  bool informative{true};

  /// The scenario's executor section (defaults where the file says nothing).
  static ExecutorParams fromScenario(const scenario::Knowledge& knowledge);
  /// Throws std::invalid_argument naming every value out of range.
  void validate() const;
  /// One "name = value unit" line per parameter (rimp-reactive prints it at start).
  std::string describe() const;
};

}  // namespace rimp::reactive
