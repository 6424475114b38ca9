#include "rimp/reactive/reconcile.hpp"

#include <cmath>

namespace rimp::reactive {
namespace {

Action subStep(ActionKind kind, int object, const Vec2& target) {
  Action a;
  a.kind = kind;
  a.object = object;
  a.target = target;
  return a;
}

// Where the gripper puts an object of radius rho down from `pose`: just ahead of the body.
Vec2 ahead(const geometry::Pose2& pose, double robot_radius, double rho) {
  return pose.position + (robot_radius + rho) * Vec2(std::cos(pose.psi), std::sin(pose.psi));
}

double radiusOf(const scenario::Knowledge& k, int id) {
  const auto* o = k.object(id);
  return o != nullptr ? o->radius : 0.0;
}

}  // namespace

Reconciliation reconcileAction(const Action& action, int held, const geometry::Pose2& pose,
                               const ObjectBeliefState* belief, const scenario::Knowledge& knowledge) {
  Reconciliation r;
  const int object = action.object;
  const double robot_radius = knowledge.robot.radius;
  auto putDownHeld = [&] {
    r.steps.push_back(subStep(ActionKind::Release, held, ahead(pose, robot_radius, radiusOf(knowledge, held))));
  };
  if (action.kind == ActionKind::Grasp) {
    if (held == object) {
      r.verdict = Reconciliation::Verdict::Done;
      r.why = "object " + std::to_string(object) + " is already in the gripper";
      return r;
    }
    if (held != 0) {
      putDownHeld();
      r.why = "holding object " + std::to_string(held) + ": putting it down first";
    }
    r.steps.push_back(action);
    return r;
  }
  if (held == object) {
    r.steps.push_back(action);
    return r;
  }
  // A release of an object not in the gripper: done already, or grasp it again first.
  if (held == 0 && belief != nullptr && (belief->placed || belief->held || belief->localized)) {
    // Only a belief that knows where the object is decides (placed, carried or localized; a
    // prior mean says nothing). A belief still "held" with an empty gripper: the release was applied after the belief was
    // last kept; the object stands where it was last carried (the held mean follows the gripper).
    const Vec2 at = belief->mean;
    const auto* region = knowledge.region(action.region);
    const bool in_region = region != nullptr && geometry::contains(region->polygon, at);
    const double off = (at - action.target).norm();
    if (in_region || off <= 1.5 * knowledge.controller.goal_tolerance) {
      r.verdict = Reconciliation::Verdict::Done;
      r.why = "object " + std::to_string(object) + " already stands at the target (" + geometry::toString(at) + ", " +
              (in_region ? "inside " + action.region : std::to_string(off) + " m from it") + ")";
      return r;
    }
  }
  if (held != 0) {
    // Held while the release of another object was under way: Fix mode carried it as a blocker.
    // Set aside clear of the release's way (at x**), not down here, where it may block it again.
    Action aside = subStep(ActionKind::Release, held, action.target);
    aside.set_aside = true;
    r.steps.push_back(aside);
  }
  // The release takes the object again itself (TakeAgainBehaviour): with the gripper empty it
  // can first clear the target of what stands on it, which a grasp run before it could not.
  Action again = action;
  again.take_again = true;
  r.steps.push_back(again);
  r.why = "object " + std::to_string(object) + " is not in the gripper (holding " +
          (held == 0 ? std::string("nothing") : std::to_string(held)) + "): " +
          (held != 0 ? "set " + std::to_string(held) + " aside, clear of the way to the target, " : std::string("")) + "grasp " +
          std::to_string(object) + " again (clearing the target first if an object stands on it), then the release";
  return r;
}

}  // namespace rimp::reactive
