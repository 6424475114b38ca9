// Reconciliation of a symbolic action with the world (issue 11): a restarted rimp-reactive gets
// the symbolic controller's current action again (transient-local) and must not redo what
// already happened while it was down, nor run an action the world no longer allows. The
// decision takes what the world says (RobotState's held object, the robot pose), the beliefs
// the controller kept (its state file) and the action, and says what to run. Plain types, no
// DDS: rimp-reactive calls it before starting each action.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/reactive/belief_tracker.hpp"
#include "rimp/reactive/execution_types.hpp"
#include "rimp/scenario/scenario.hpp"

#include <string>
#include <vector>

namespace rimp::reactive {

struct Reconciliation {
  enum class Verdict {
    Run,   ///< run `steps` in order; the last is the action itself
    Done,  ///< the action's effect already holds: report it succeeded without moving
  };
  Verdict verdict{Verdict::Run};
  /// Run: sub-steps before the action (put down another held object where the robot stands),
  /// then the action (with take_again set when its object has to be grasped again). Ids are left 0 for the caller to number.
  std::vector<Action> steps;
  std::string why;  ///< for the log and, when Done, the result's message
};

/// The cases, with `held` the object RobotState says is in the gripper (0: none):
/// - Grasp(i), held == i: Done (the grasp happened while the controller was down: carry on).
/// - Grasp(i), held == j != 0: put j down where the robot stands, then the grasp.
/// - Release(i, r), held == i: Run (the normal case).
/// - Release(i, r), held == 0, and object i stands at the target (its belief, placed, carried
///   or localized, has its mean inside region r or within 1.5 goal tolerances of the target):
///   Done. A belief still "held" while
///   the gripper is empty (the release was applied after the last save) counts where it was
///   last carried.
/// - Release(i, r), held != i, otherwise: re-planned as set aside what is held (if anything;
///   Action::set_aside: at x** clear of the way to r's target, as Fix mode would have put it),
///   then the release with Action::take_again: it grasps i again (after clearing the target of
///   an object standing on it, while the gripper is empty) and goes on.
/// `belief` is the kept belief of action.object (may be null: then nothing is known of it).
Reconciliation reconcileAction(const Action& action, int held, const geometry::Pose2& pose,
                               const ObjectBeliefState* belief, const scenario::Knowledge& knowledge);

}  // namespace rimp::reactive
