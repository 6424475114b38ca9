// Action execution of the reactive controller (paper §V; reactive.md §4-§6): turns the
// symbolic controller's GraspObject / ReleaseObject into motion, gripper commands and plan
// requests. The executor is a small state machine over named parts (one header each):
//   belief_tracker    the online belief (Kalman filter per object)
//   sensed_map        scan returns -> cells, carving, clusters, clearance queries, planning map
//   replan_monitor    conditions (i), (ii), (iii) and ours, each firing with its values
//   progress_checker  "no progress for T s"
//   guide             GlobalGuide: grid (a grid path for the law) or none (the law alone)
//   behaviours/       grasp, carry_release, disassemble (Fix mode), recovery (back up)
// It runs one action at a time: picks the behaviours, forwards the asynchronous answers to the
// running one and reports the outcome.
//
// Plain types, no DDS, no clock: the caller feeds one StepInput per simulator step and the
// asynchronous answers (plans, gripper results); every output is in the StepOutput of a step.
// The same object runs inside rimp-reactive and inside in-process system tests.
#pragma once

#include "rimp/plan/plan_request.hpp"
#include "rimp/reactive/belief_tracker.hpp"
#include "rimp/reactive/controller.hpp"
#include "rimp/reactive/execution_types.hpp"
#include "rimp/reactive/executor_params.hpp"
#include "rimp/scenario/scenario.hpp"

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace rimp::reactive {

class Behaviour;
class ExecutionContext;
class SensedMap;

class ActionExecutor {
 public:
  /// Throws std::invalid_argument when the scenario's workspace or parameters cannot be used.
  ActionExecutor(const scenario::Knowledge& knowledge, ExecutorParams params = {});
  ~ActionExecutor();
  ActionExecutor(const ActionExecutor&) = delete;
  ActionExecutor& operator=(const ActionExecutor&) = delete;

  /// A new action (a repeated id is ignored). A running action is aborted (its outcome is
  /// FailureReason::Aborted in the next step's output).
  void startAction(const Action& action);

  /// The planner's answer to request_id (stale answers are ignored).
  void onPlan(std::uint64_t request_id, const plan::PlanResult& result);

  /// The simulator's answer to a gripper command.
  void onGripperResult(std::uint64_t command_id, bool accepted, const std::string& reason);

  /// One control step.
  StepOutput step(const StepInput& input);

  const std::vector<ObjectBeliefState>& beliefs() const;
  const ObjectBeliefState* belief(int id) const;
  /// Replaces the beliefs of the objects listed (a restarted rimp-reactive resuming its run);
  /// held_drift as BeliefTracker::restoreBeliefs.
  void restoreBeliefs(const std::vector<ObjectBeliefState>& beliefs, double held_drift = 0.0);
  /// Objects the task had placed that Fix mode moved out of their region, each with where the
  /// task had released it: the running release puts them back once it is done. With the beliefs,
  /// what a restarted rimp-reactive must keep (its state file).
  std::vector<std::pair<int, Vec2>> putBacks() const;
  /// Put-backs owed from before a restart (call after restoreBeliefs; one whose object already
  /// stands at its place is dropped). The next task release does them after its own release, the
  /// next grasp before its grasp; startPutBacks does them alone.
  void restorePutBacks(const std::vector<std::pair<int, Vec2>>& put_backs);
  /// Runs the owed put-backs alone as action `id` (a release of `object` found done after a
  /// restart): it succeeds once each was tried. Nothing owed: it succeeds at once.
  void startPutBacks(std::uint64_t id, int object);
  /// A task release of `object` in `region` done without an action (the object already stood
  /// at the target): recorded as if the release had run, so Fix mode leaves it there.
  void recordTaskRelease(int object, const std::string& region);
  /// The map as the planner should see it: known + recognized polygons, sensed obstacles
  /// (disks) and the movable objects other than `except_object` (disks at their means).
  plan::PlanningMap planningMap(int except_object) const;
  const ExecutorStatus& status() const;
  const ExecutorParams& params() const { return params_; }
  bool busy() const { return current_ != nullptr; }
  /// True while nothing can happen until another process answers: no action (the symbolic
  /// controller's next one), a plan requested and not yet received, or a gripper command not
  /// yet confirmed. In lockstep rimp-reactive holds sim time still then, so the sim time a run
  /// takes does not depend on how fast messages travel (the same seed gives the same run).
  bool waitingForPeer() const;
  /// The waypoints of the plan being followed (empty when none).
  const std::vector<plan::PlannedWaypoint>& waypoints() const;

 private:
  struct Current {
    Action action;
    std::deque<std::unique_ptr<Behaviour>> agenda;
  };
  void begin(const Action& action, bool put_backs_only);
  void updateFamiliar(const StepInput& in);
  void runAgenda(const StepInput& in, StepOutput& out);
  void finish(StepOutput& out, bool ok, FailureReason reason, const std::string& message);

  scenario::Knowledge knowledge_;
  ExecutorParams params_;
  std::unique_ptr<ReactiveController> controller_;
  std::unique_ptr<BeliefTracker> tracker_;
  std::unique_ptr<SensedMap> map_;
  std::unique_ptr<ExecutionContext> ctx_;
  std::set<std::uint64_t> seen_actions_;
  std::unique_ptr<Current> current_;  ///< the running action, or null
  std::optional<ActionOutcome> pending_outcome_;
  std::vector<std::pair<int, Vec2>> owed_put_backs_;  ///< restored, not yet handed to a behaviour
  geometry::Pose2 last_pose_;
  int last_held_{0};  ///< the held object of the last step (a new grasp forgets the returns where it stood)
  bool familiar_built_{false};
};

}  // namespace rimp::reactive
