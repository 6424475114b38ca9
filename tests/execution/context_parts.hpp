// The executor's parts wired into one ExecutionContext the way ActionExecutor wires them (a
// controller that knows the known walls and the objects' radii, a belief tracker, a sensed map),
// without the executor and without a simulator: for the tests of behaviours and of the law.
#pragma once

#include "rimp/reactive/execution_context.hpp"
#include "rimp/scenario/scenario.hpp"

#include <utility>
#include <vector>

namespace rimp::test {

struct ContextParts {
  /// Which misses the tracker applies: its own defaults, or the ones the executor derives from
  /// the scenario's executor settings and sensor (MissPolicy::fromSettings).
  enum class Misses { kDefault, kFromSettings };

  explicit ContextParts(const scenario::Knowledge& knowledge, reactive::ExecutorParams p = {},
                        Misses misses = Misses::kDefault)
      : k(knowledge), params(std::move(p)),
        controller(k.workspace.boundary, k.robot.radius, reactive::ReactiveParams::fromScenario(k.robot, k.controller)),
        tracker(k, params.held_covariance,
                misses == Misses::kFromSettings ? reactive::MissPolicy::fromSettings(params, k.sensor)
                                                : reactive::MissPolicy{}),
        map(k, params), ctx(k, params, controller, tracker, map) {
    std::vector<geometry::Polygon> familiar;
    for (const auto& w : k.workspace.known) familiar.push_back(w.vertices);
    std::vector<double> radii;
    for (const auto& o : k.objects) radii.push_back(o.radius);
    controller.setFamiliarPolygons(familiar, radii);
  }

  scenario::Knowledge k;
  reactive::ExecutorParams params;
  reactive::ReactiveController controller;
  reactive::BeliefTracker tracker;
  reactive::SensedMap map;
  reactive::ExecutionContext ctx;
};

}  // namespace rimp::test
