// Fix mode (reactive.md §6, a reconstruction): DisassembleObject(j, x**) while ReleaseObject(i)
// is blocked by the movable object j: set i down where it is, grasp j, carry it to x**, release
// it (its position is remembered, paper Remark 1), grasp i again. A failure on the way first
// restores what the symbolic controller believes (i in the gripper) and then reports Blocked.
#pragma once

#include "rimp/reactive/behaviours/behaviour.hpp"

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace rimp::reactive {

/// Whether the object stands where the task's last ReleaseObject put it (and no one holds it).
/// Moving it undoes part of the task, so Fix mode takes it only when nothing else will do, and
/// puts it back (issue 10, problem 3).
bool settled(const ObjectBeliefState& b);

/// The object that blocks releasing `carried` at `goal`: one occupying the release spot, or,
/// when the carried body stalled, the nearest one within params.blocker_stall_gap of it. An
/// object the task has not placed is preferred to a settled() one at any distance.
std::optional<int> blockerOf(const ExecutionContext& ctx, int carried, const Vec2& goal, const Vec2& carried_centre,
                             bool stalled);

/// Whether `object` occupies the release spot of `carried` at `goal` (the first test of blockerOf).
bool occupiesTarget(const ExecutionContext& ctx, int carried, int object, const Vec2& goal);

/// Another release spot for `carried` in the task region that holds `goal` (the region's centre
/// inside it, on a grid of params.release_spot_step): clear of every object as blockerOf
/// counts it, free for the object's disk plus params.fix_clearance, reachable by the carried
/// body from `carried_centre`; the nearest to `goal`. None when the region has no such spot.
std::optional<Vec2> freeSpotInRegion(const ExecutionContext& ctx, int carried, const Vec2& goal,
                                     const Vec2& carried_centre);

/// x** for `object`: candidates on rings around it, reachable while carrying it, away from the
/// way the blocked release takes to `goal` (more than 2 (r + rho_max) + rho from a path computed
/// without it), outside every task region; the cheapest by carry distance plus a share of the
/// distance to the robot.
std::optional<Vec2> dropPoint(const ExecutionContext& ctx, int object, const Vec2& robot, const Vec2& goal);

class DisassembleBehaviour final : public Behaviour {
 public:
  /// carried: i (set down, then grasped again); blocker: j; drop: x**. aside: where i is set
  /// down (carried there first); none: where it is.
  DisassembleBehaviour(int carried, int blocker, const Vec2& drop, const std::optional<Vec2>& aside = std::nullopt);
  /// The way back for a settled() blocker Fix mode moved: grasp it where x** left it, carry it to
  /// `home` (where the task had released it) and release it there. Runs with the gripper empty,
  /// after the blocked release is done; a failure sets down what is held before reporting.
  /// `region` (the task's region of it; empty: none): a carry that stalls inside it releases there.
  static std::unique_ptr<DisassembleBehaviour> putBack(int object, const Vec2& home, const geometry::Polygon& region);
  /// Fix mode with `carried` already down (a restarted release): grasp j, carry it to x**,
  /// release it, grasp `carried`. A failure restores as the full episode does.
  static std::unique_ptr<DisassembleBehaviour> clearFirst(int carried, int blocker, const Vec2& drop);
  std::string name() const override;
  int object() const override { return blocker_; }
  BehaviourState step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) override;
  void onPlan(ExecutionContext& ctx, std::uint64_t request_id, const plan::PlanResult& plan) override;
  void onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) override;
  bool waitingForPeer() const override;
  const std::vector<plan::PlannedWaypoint>& waypoints() const override;

 private:
  BehaviourState subFailed(ExecutionContext& ctx, const StepInput& in, StepOutput& out, const BehaviourResult& r);

  DisassembleBehaviour() = default;

  int carried_{0};  // 0: a put-back (nothing to take again)
  int blocker_{0};
  Vec2 drop_;
  std::deque<std::unique_ptr<Behaviour>> agenda_;
  // Set once a sub-step failed: the failure to report after i is in the gripper again.
  std::optional<std::pair<FailureReason, std::string>> restoring_;
};

/// A behaviour that chooses on its first step which behaviour does the work (inner_) and then
/// hands everything on to it: the restart behaviours below.
class DelegatingBehaviour : public Behaviour {
 public:
  void onPlan(ExecutionContext& ctx, std::uint64_t request_id, const plan::PlanResult& plan) override {
    if (inner_) inner_->onPlan(ctx, request_id, plan);
  }
  void onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) override {
    if (inner_) inner_->onGripper(command_id, accepted, reason);
  }
  bool waitingForPeer() const override { return inner_ && inner_->waitingForPeer(); }
  const std::vector<plan::PlannedWaypoint>& waypoints() const override {
    return inner_ ? inner_->waypoints() : Behaviour::waypoints();
  }

 protected:
  std::unique_ptr<Behaviour> inner_;
};

/// A release whose object is not in the gripper (Action::take_again: rimp-reactive restarted
/// while the object was set down, inside Fix mode or before a regrasp): takes the object again
/// so the release can go on. When an object that the task has not placed stands on the release
/// target, it is moved to x** first, while the gripper is empty; taking the object first would
/// only carry it to the blocked target, set it down there and grasp it once more (issue 11: a
/// grasp and a release the undisturbed run does not make). With the object already held it
/// succeeds at once.
class TakeAgainBehaviour final : public DelegatingBehaviour {
 public:
  TakeAgainBehaviour(int object, const Vec2& target) : object_(object), target_(target) {}
  std::string name() const override;
  int object() const override { return object_; }
  BehaviourState step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) override;

 private:
  int object_;
  Vec2 target_;  // inner_: Fix mode then the grasp, or the grasp alone
};

/// Sets down a held object that is not the release's (Action::set_aside: rimp-reactive restarted
/// while Fix mode carried the blocker j): carries it to x** for the release's target (dropPoint,
/// the place Fix mode would have taken it to) and releases it there. Set down where the robot
/// stands, j may stand in that release's way and be taken once more. Without an x**, or when the
/// carry there fails, it sets the object down where the robot is.
class SetAsideBehaviour final : public DelegatingBehaviour {
 public:
  SetAsideBehaviour(int object, const Vec2& away_from) : object_(object), away_from_(away_from) {}
  std::string name() const override;
  int object() const override { return object_; }
  BehaviourState step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) override;

 private:
  int object_;
  Vec2 away_from_;
  bool here_{false};  // inner_ sets down where the robot is
};

}  // namespace rimp::reactive
