// In-process wiring of the simulator, the reactive action executor and the informative
// planner (PlanSys2's monolithic mode): the same libraries the processes run, in lockstep,
// deterministic and fast. Plans are computed synchronously between two steps.
#pragma once

#include "rimp/informative/informative_planner.hpp"
#include "rimp/reactive/action_executor.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/sim/simulator.hpp"

#include <optional>
#include <vector>

namespace rimp::test {

class SystemHarness {
 public:
  /// params: the executor's parameters; by default the scenario's executor section.
  explicit SystemHarness(const scenario::ScenarioWithTruth& s, std::uint64_t seed = 1,
                         std::optional<reactive::ExecutorParams> params = std::nullopt)
      : scenario_(s), sim_(s, seed),
        executor_(s.knowledge, params ? *params : reactive::ExecutorParams::fromScenario(s.knowledge)) {}

  /// Runs `action` until it ends or `max_time` sim seconds pass. Returns its outcome.
  std::optional<reactive::ActionOutcome> run(const reactive::Action& action, double max_time) {
    executor_.startAction(action);
    const double end = sim_.robotState().time + max_time;
    while (sim_.robotState().time < end) {
      auto out = stepOnce();
      if (out.outcome && out.outcome->action_id == action.id) return out.outcome;
    }
    return std::nullopt;
  }

  reactive::StepOutput stepOnce() {
    const auto state = sim_.robotState();
    reactive::StepInput in;
    in.time = state.time;
    in.pose = state.pose;
    in.held_object = state.held_object;
    const auto scan = sim_.scan();
    reactive::Scan s;
    s.ranges = scan.ranges;
    s.angles = scan.angles;
    s.range_max = scan.range_max;
    in.scan = s;
    for (const auto& m : sim_.cameraMeasurements()) in.camera.push_back({m.object_id, m.y, m.covariance});
    for (const auto& p : sim_.recognizedPolygons()) in.recognized.push_back({p.name, p.vertices});
    auto out = executor_.step(in);
    if (out.plan_request) {
      ++plans_;
      last_plan_ = planner_.plan(out.plan_request->request);
      executor_.onPlan(out.plan_request->request_id, last_plan_);
    }
    if (out.gripper) {
      sim::GripperRequest g;
      g.action = out.gripper->grasp ? sim::GripperAction::Grasp : sim::GripperAction::Release;
      g.object_id = out.gripper->object;
      const auto r = sim_.grip(g);
      executor_.onGripperResult(out.gripper->command_id, r.success, r.reason);
    }
    // Held still: the executor's command is dropped, as if the body were wedged (a scripted stall).
    sim_.setCommand(hold_ ? 0.0 : out.v, hold_ ? 0.0 : out.omega);
    sim_.step();
    return out;
  }
  /// While on, the robot does not move whatever the executor commands.
  void holdStill(bool on) { hold_ = on; }

  sim::Simulator& sim() { return sim_; }
  reactive::ActionExecutor& executor() { return executor_; }
  int plans() const { return plans_; }
  const informative::PlanResult& lastPlan() const { return last_plan_; }

 private:
  scenario::ScenarioWithTruth scenario_;
  sim::Simulator sim_;
  reactive::ActionExecutor executor_;
  informative::InformativePlanner planner_;
  informative::PlanResult last_plan_;
  int plans_{0};
  bool hold_{false};
};

}  // namespace rimp::test
