// ReleaseObject(i, l) (paper §V): carry the held object to the target (the region's centroid)
// with the carrying law, release it and back off. Towards the action's own region, Fix mode
// watches for a movable object that blocks the release and runs DisassembleObject first
// (invisible to the symbolic controller). Without a target it only sets the object down where
// it is (Fix mode's first step).
#pragma once

#include "rimp/reactive/behaviours/behaviour.hpp"
#include "rimp/reactive/behaviours/recovery.hpp"

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rimp::reactive {

class CarryReleaseBehaviour final : public Behaviour {
 public:
  enum class Phase { Carry, Release, WaitGrip, BackOff, PutBack };

  /// target: where the carried object's centre goes (none: set down here). release_goal: the
  /// action's own region (Fix-mode checks apply).
  CarryReleaseBehaviour(int object, std::optional<Vec2> target, bool release_goal)
      : object_(object), target_(target), release_goal_(release_goal),
        phase_(target ? Phase::Carry : Phase::Release) {}
  static std::unique_ptr<CarryReleaseBehaviour> setDown(int object) {
    return std::make_unique<CarryReleaseBehaviour>(object, std::nullopt, false);
  }
  /// Only the put-backs of `displaced` (object, where the task had released it), with the
  /// gripper empty: what a restarted executor still owes from a release of `object` that ran
  /// before the restart. Succeeds when each was tried (a failed one is logged, as after a release).
  static std::unique_ptr<CarryReleaseBehaviour> putBacks(int object, std::vector<std::pair<int, Vec2>> displaced);
  std::string name() const override;
  int object() const override { return object_; }
  void start(ExecutionContext& ctx, const StepInput& in) override;
  BehaviourState step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) override;
  void onPlan(ExecutionContext& ctx, std::uint64_t request_id, const plan::PlanResult& plan) override;
  void onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) override;
  bool waitingForPeer() const override;
  const std::vector<plan::PlannedWaypoint>& waypoints() const override;
  /// A put-back's carry: a stall with the carried centre inside `region` releases there (the
  /// region is what the task asked for; the in-place turns near the target can swing the
  /// centre past it).
  void acceptInside(const geometry::Polygon& region) { accept_ = region; }
  /// Where the carried object's centre goes now (another spot of the region when the task had
  /// put an object on the first one).
  const std::optional<Vec2>& target() const { return target_; }
  /// Objects the task had placed that Fix mode moved during this release, with where they were:
  /// put back once the release is done.
  const std::vector<std::pair<int, Vec2>>& displaced() const { return displaced_; }
  /// Put-backs owed from before a restart: done with this release's own once it is done.
  void owe(const std::vector<std::pair<int, Vec2>>& displaced);

 private:
  BehaviourState carry(ExecutionContext& ctx, const StepInput& in, StepOutput& out);
  /// A stall while carrying: the next rung of the recovery ladder, or Blocked with what was tried.
  BehaviourState recover(ExecutionContext& ctx, const StepInput& in, StepOutput& out,
                         std::optional<CarryRecovery::Rung> rung);
  /// The rung's back off ended: go on as the rung says.
  BehaviourState afterBackOff(ExecutionContext& ctx, const StepInput& in, StepOutput& out);
  BehaviourState blocked(const std::string& why);
  BehaviourState putBack(ExecutionContext& ctx, const StepInput& in, StepOutput& out);
  /// The release as it goes (step() without the debts of a failure).
  BehaviourState proceed(ExecutionContext& ctx, const StepInput& in, StepOutput& out);
  /// The release failed while Fix mode had moved objects the task had placed: those debts are
  /// paid first (set down what is held, put each one back, grasp object_ again if it was held),
  /// then the failure is reported with what became of each (issue 10: execution must not leave
  /// the task undone). Returns Failed at once when nothing is owed.
  BehaviourState settleDebts(ExecutionContext& ctx, const StepInput& in, StepOutput& out);

  int object_;
  std::optional<Vec2> target_;
  bool release_goal_;
  Phase phase_;
  std::unique_ptr<Behaviour> fix_;  // DisassembleObject running inside this release
  std::vector<std::pair<int, Vec2>> displaced_;
  std::optional<geometry::Polygon> accept_;
  std::unique_ptr<Behaviour> put_back_;  // Phase::PutBack: the way back of displaced_.front()
  std::unique_ptr<GlobalGuide> guide_;
  std::optional<ProgressChecker> progress_;
  std::uint64_t gripper_id_{0};
  std::optional<std::pair<bool, std::string>> gripper_answer_;
  BackUp back_off_;
  // The recovery ladder (behaviours/recovery.hpp).
  CarryRecovery ladder_;
  std::optional<CarryRecovery::Stall> stall_;   // the latest stall
  std::optional<CarryRecovery::Rung> rung_;     // the rung whose back off is running
  std::optional<ExecutionContext::Avoid> avoid_;  // Reroute: the spot to route around
  BackUp retreat_;
  Vec2 retreat_from_{0.0, 0.0};
  std::deque<std::unique_ptr<Behaviour>> regrasp_;  // Regrasp: set down, then grasp again
  bool restoring_{false};  // the grasp from another side failed: grasping it from any side
  // settleDebts(): the failure to report once the put-backs it owes are done, the steps left
  // (each with the displaced object it puts back, 0 for a set-down or the grasp of object_ again)
  // and what became of each.
  std::optional<BehaviourResult> owed_failure_;
  std::deque<std::pair<int, std::unique_ptr<Behaviour>>> debts_;
  std::string debts_note_;
};

}  // namespace rimp::reactive
